#!/usr/bin/python3
"""The campaign driver's config reader under mutation (docs/reliability.md §4): 3000 seeded
mutations of tests/examples/campaign_tiny.json (a key removed, a value replaced by another type,
a negative, zero, NaN, huge or empty value, an unknown key added) are each either accepted, and
then planned without error, or refused with the driver's ConfigError naming a JSON path that
starts with 'config' (never a KeyError, TypeError or other crash).
Usage: campaign_config_mutations.py CAMPAIGN_PY CONFIG WORKDIR"""
import copy
import importlib.util
import json
import os
import random
import sys

spec = importlib.util.spec_from_file_location("campaign", sys.argv[1])
campaign = importlib.util.module_from_spec(spec)
spec.loader.exec_module(campaign)
base = json.load(open(sys.argv[2]))
work = sys.argv[3]
os.makedirs(work, exist_ok=True)
rng = random.Random(20261218)
replacements = [-1, 0, -0.5, 1e308, float("nan"), "", "x", None, True, [], {}, [1, 2], {"a": 1}]


def slots(node, path=()):
    """Every (container, key) below node."""
    out = []
    if isinstance(node, dict):
        for k, v in node.items():
            out.append((node, k))
            out += slots(v)
    elif isinstance(node, list):
        for i, v in enumerate(node):
            out.append((node, i))
            out += slots(v)
    return out


accepted = refused = 0
path = os.path.join(work, "mutated.json")
for case in range(3000):
    c = copy.deepcopy(base)
    for _ in range(rng.randint(1, 3)):
        where = slots(c)
        if not where:
            break
        node, key = rng.choice(where)
        action = rng.random()
        if action < 0.3 and isinstance(node, dict):
            del node[key]
        elif action < 0.9:
            node[key] = copy.deepcopy(rng.choice(replacements))
        elif isinstance(node, dict):
            node["unknown_" + str(case)] = 1
    with open(path, "w") as f:
        json.dump(c, f)
    try:
        cfg = campaign.read_config(path)
        campaign.plan(cfg, os.path.join(work, "out"))
        accepted += 1
    except campaign.ConfigError as e:
        if not (str(e).startswith("config") or str(e).startswith(path)):
            sys.exit(f"case {case}: a refusal without a JSON path: {e}\n{json.dumps(c)}")
        refused += 1
    except Exception as e:  # noqa: BLE001 - any other exception is the failure this test looks for
        sys.exit(f"case {case}: {type(e).__name__}: {e}\n{json.dumps(c)}")
print(f"campaign config mutations: {accepted} accepted and planned, {refused} refused by JSON path, 0 crashes")
