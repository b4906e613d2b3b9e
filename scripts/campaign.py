#!/usr/bin/python3
"""The study's campaign, SFRC0-3 x strain rates, from one config (docs/campaign.md):

    /usr/bin/python3 scripts/campaign.py CONFIG --out DIR [--jobs N] [--threads T]   run what is missing, then gather
    /usr/bin/python3 scripts/campaign.py CONFIG --out DIR --plan       list the runs and their state
    /usr/bin/python3 scripts/campaign.py CONFIG --out DIR --task ID    run one run (a job-array task)
    /usr/bin/python3 scripts/campaign.py CONFIG --out DIR --slurm      write DIR/slurm/ job arrays
    /usr/bin/python3 scripts/campaign.py CONFIG --out DIR --gather     only the tables and figures

For every mix it builds the SHPB specimen (examples/build_specimen), runs the quasi-static
compression test of the same mix (examples/compression), and runs the SHPB test at every rate
(examples/shpb) on that specimen, with the DIF against that static strength. One folder per run:
DIR/<mix>/specimen, DIR/<mix>/static, DIR/<mix>/shpb_<rate>. A run whose results.json exists is
skipped; one that left a checkpoint.bin resumes from it (--resume), so an interrupted campaign
started again goes on where it stopped. Independent runs go JOBS at a time. SIGINT/SIGTERM stop
the running programs at their next step boundary (each writes its checkpoint) and the driver
exits with 128 + the signal. At the end: DIR/campaign.md (the table), DIR/campaign.json and the
figures DIR/figures/*.png; with --run-figures also every run's own figures (scripts/plot_run.py).
Progress (runs done, running, elapsed, ETA) goes to stderr.
"""
import argparse
import copy
import csv
import json
import math
import os
import signal
import subprocess
import sys
import time

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
PYTHON = "/usr/bin/python3"


class ConfigError(Exception):
    pass


def need(obj, path, key, kind):
    """obj[key] of the given type, or a ConfigError naming the full JSON path."""
    if not isinstance(obj, dict) or key not in obj:
        raise ConfigError(f"{path}.{key} is missing")
    v = obj[key]
    ok = {"number": lambda x: isinstance(x, (int, float)) and not isinstance(x, bool) and math.isfinite(x),
          "string": lambda x: isinstance(x, str) and x != "",
          "object": lambda x: isinstance(x, dict),
          "array": lambda x: isinstance(x, list) and len(x) > 0}[kind]
    if not ok(v):
        raise ConfigError(f"{path}.{key} must be a {'non-empty ' if kind in ('string', 'array') else ''}{kind}")
    return v


def positive(obj, path, key):
    v = need(obj, path, key, "number")
    if v <= 0:
        raise ConfigError(f"{path}.{key} must be > 0, got {v}")
    return v


def read_config(path):
    try:
        with open(path) as f:
            c = json.load(f)
    except (OSError, ValueError) as e:
        raise ConfigError(f"{path}: {e}")
    if not isinstance(c, dict):
        raise ConfigError("config must be a JSON object")
    known = {"description", "mixes", "specimen", "groups", "static", "shpb", "rates", "jobs", "bin"}
    for k in c:
        if k not in known:
            raise ConfigError(f"config.{k} is not a known key (known: {', '.join(sorted(known))})")
    names = set()
    for i, m in enumerate(need(c, "config", "mixes", "array")):
        p = f"config.mixes[{i}]"
        name = need(m, p, "name", "string")
        vf = need(m, p, "fiber_volume_fraction", "number")
        if not 0 <= vf < 0.2:
            raise ConfigError(f"{p}.fiber_volume_fraction must be in [0, 0.2), got {vf}")
        if name in names or "/" in name:
            raise ConfigError(f"{p}.name '{name}' is repeated or holds a '/'")
        names.add(name)
    spec = need(c, "config", "specimen", "object")
    if "fiber" in spec and not isinstance(spec["fiber"], dict):
        raise ConfigError("config.specimen.fiber must be an object")
    need(c, "config", "groups", "string")
    st = need(c, "config", "static", "object")
    geometry = need(st, "config.static", "geometry", "string")
    if geometry not in ("cylinder_of_diameter", "same_specimen"):
        raise ConfigError("config.static.geometry must be 'cylinder_of_diameter' or 'same_specimen'")
    if geometry == "cylinder_of_diameter":
        positive(st, "config.static", "height_ratio")
        # The static cylinder takes the specimen's diameter (or its smaller box side); the rest of
        # the specimen spec is build_specimen's to check, with its own JSON paths.
        domain = need(spec, "config.specimen", "domain", "object")
        if domain.get("shape") == "cylinder":
            positive(domain, "config.specimen.domain", "diameter")
        else:
            size = need(domain, "config.specimen.domain", "size", "array")
            if len(size) != 3 or not all(isinstance(x, (int, float)) and not isinstance(x, bool) and x > 0 for x in size):
                raise ConfigError("config.specimen.domain.size must be three numbers > 0")
    need(st, "config.static", "test", "object")
    sh = need(c, "config", "shpb", "object")
    source = need(sh, "config.shpb", "source", "object")
    if "amplitude" in source:
        need(source, "config.shpb.source", "amplitude", "number")
    elif "strains" in source:
        strains = need(source, "config.shpb.source", "strains", "array")
        if not all(isinstance(e, (int, float)) and not isinstance(e, bool) and math.isfinite(e) for e in strains):
            raise ConfigError("config.shpb.source.strains must hold numbers")
    else:
        raise ConfigError("config.shpb.source needs an 'amplitude' or 'strains' (what each rate scales)")
    for k in ("specimen", "specimen_file", "static_strength"):
        if k in sh:
            raise ConfigError(f"config.shpb.{k} is set by the campaign (leave it out)")
    rates = set()
    for i, r in enumerate(need(c, "config", "rates", "array")):
        p = f"config.rates[{i}]"
        name = need(r, p, "name", "string")
        positive(r, p, "amplitude_scale")
        if name in rates or "/" in name:
            raise ConfigError(f"{p}.name '{name}' is repeated or holds a '/'")
        rates.add(name)
    if "jobs" in c and (not isinstance(c["jobs"], int) or isinstance(c["jobs"], bool) or c["jobs"] < 1):
        raise ConfigError("config.jobs must be a whole number >= 1")
    return c


def scaled_source(source, s):
    """The incident source with its amplitude times s (trapezoid/half-sine amplitude, or every
    strain of a table)."""
    src = copy.deepcopy(source)
    if "amplitude" in src:
        src["amplitude"] *= s
    else:
        src["strains"] = [e * s for e in src["strains"]]
    return src


class Run:
    def __init__(self, ident, kind, mix, rate, folder, deps, program, config):
        self.id, self.kind, self.mix, self.rate = ident, kind, mix, rate
        self.dir, self.deps, self.program, self.config = folder, deps, program, config
        self.proc, self.started, self.log = None, None, None

    @property
    def name(self):
        return f"{self.mix}/{os.path.basename(self.dir)}"

    def done(self):
        return os.path.exists(os.path.join(self.dir, "results.json"))

    def state(self):
        if self.done():
            return "done"
        if os.path.exists(os.path.join(self.dir, "checkpoint.bin")):
            return "checkpointed"
        return "to run"


def plan(c, out):
    """The runs in a fixed order (a run's id is its index: the job-array task number)."""
    runs = []
    for m in c["mixes"]:
        mix = m["name"]
        base = os.path.join(out, mix)
        spec = copy.deepcopy(c["specimen"])
        spec.setdefault("fiber", {})["volume_fraction"] = m["fiber_volume_fraction"]
        spec["description"] = f"{mix}: {100 * m['fiber_volume_fraction']:g} % fibres ({c.get('description', '')})"
        sp_dir = os.path.join(base, "specimen")
        runs.append(Run(len(runs), "specimen", mix, None, sp_dir, [], "build_specimen", spec))
        specimen = runs[-1]
        st = c["static"]
        cfg = {"description": f"{mix}: quasi-static compression (campaign)", "groups": c["groups"],
               "test": copy.deepcopy(st["test"])}
        deps = []
        if st["geometry"] == "same_specimen":
            cfg["specimen_file"] = os.path.abspath(os.path.join(sp_dir, "specimen.json"))
            deps = [specimen.id]
        else:
            cyl = copy.deepcopy(spec)
            d = cyl["domain"]["diameter"] if cyl["domain"].get("shape") == "cylinder" else min(cyl["domain"]["size"][:2])
            cyl["domain"] = {"shape": "cylinder", "diameter": d, "height": st["height_ratio"] * d}
            cfg["specimen"] = cyl
        runs.append(Run(len(runs), "static", mix, None, os.path.join(base, "static"), deps, "compression", cfg))
        static = runs[-1]
        for r in c["rates"]:
            cfg = copy.deepcopy(c["shpb"])
            cfg["description"] = f"{mix} at rate '{r['name']}' (amplitude x {r['amplitude_scale']:g}; campaign)"
            cfg["groups"] = c["groups"]
            cfg["specimen_file"] = os.path.abspath(os.path.join(sp_dir, "specimen.json"))
            cfg["source"] = scaled_source(c["shpb"]["source"], r["amplitude_scale"])
            cfg["static_strength"] = {"source": "compression",
                                      "results_file": os.path.abspath(os.path.join(static.dir, "results.json"))}
            runs.append(Run(len(runs), "shpb", mix, r["name"], os.path.join(base, "shpb_" + r["name"]),
                            [specimen.id, static.id], "shpb", cfg))
    return runs


def write_atomically(path, text):
    tmp = f"{path}.tmp.{os.getpid()}"
    with open(tmp, "w") as f:
        f.write(text)
        f.flush()
        os.fsync(f.fileno())
    os.replace(tmp, path)


def command(run, bindir, threads=1):
    os.makedirs(run.dir, exist_ok=True)
    cfg_path = os.path.join(run.dir, "config.json")
    write_atomically(cfg_path, json.dumps(run.config, indent=1) + "\n")
    cmd = [os.path.join(bindir, run.program), cfg_path, "--out", run.dir]
    if run.program in ("compression", "shpb"):
        cmd += ["--quiet", "--threads", str(threads)]
        if os.path.exists(os.path.join(run.dir, "checkpoint.bin")):
            cmd += ["--resume"]
    return cmd


stop_signal = [0]


def on_signal(sig, frame):
    stop_signal[0] = sig


def execute(runs, todo, jobs, bindir, threads=1):
    """Runs `todo` (ids) in dependency order, up to `jobs` at a time. Returns the failed runs."""
    signal.signal(signal.SIGINT, on_signal)
    signal.signal(signal.SIGTERM, on_signal)
    pending = [runs[i] for i in todo]
    running, failed, durations = [], [], []
    start, last_line = time.time(), 0.0
    total = len(pending)
    while pending or running:
        if stop_signal[0]:
            for r in running:
                r.proc.send_signal(signal.SIGTERM)  # each writes its checkpoint at its next step
            for r in running:
                r.proc.wait()
                r.log.close()
            names = ", ".join(r.name for r in running) or "none"
            print(f"campaign: stopped by signal {stop_signal[0]}; runs checkpointed: {names}. "
                  "Run the same command again to go on.", file=sys.stderr)
            sys.exit(128 + stop_signal[0])
        for r in list(running):
            rc = r.proc.poll()
            if rc is None:
                continue
            r.log.close()
            running.remove(r)
            if rc == 0 and r.done():
                durations.append(time.time() - r.started)
            else:
                failed.append(r)
                print(f"campaign: {r.name} failed (exit {rc}); see {os.path.join(r.dir, 'run.log')}", file=sys.stderr)
        blocked = {r.id for r in failed}
        for r in list(pending):
            if any(d in blocked for d in r.deps):
                pending.remove(r)
                failed.append(r)
                blocked.add(r.id)
                print(f"campaign: {r.name} not run (a run it needs failed)", file=sys.stderr)
        for r in list(pending):
            if len(running) >= jobs:
                break
            if all(runs[d].done() for d in r.deps):
                pending.remove(r)
                cmd = command(r, bindir, threads)
                r.log = open(os.path.join(r.dir, "run.log"), "a")
                r.log.write("$ " + " ".join(cmd) + "\n")
                r.log.flush()
                r.proc = subprocess.Popen(cmd, stdout=r.log, stderr=subprocess.STDOUT, cwd=ROOT)
                r.started = time.time()
                running.append(r)
        now = time.time()
        if now - last_line > 10 or (not pending and not running):
            done = len(durations)
            mean = sum(durations) / done if done else float("nan")
            left = len(pending) + len(running)
            eta = mean * left / max(1, jobs) if done else float("nan")
            print(f"campaign: {done}/{total} done, running {', '.join(r.name for r in running) or '-'}; "
                  f"elapsed {now - start:.0f} s, ETA {'?' if math.isnan(eta) else f'{eta:.0f} s'}", file=sys.stderr)
            last_line = now
        time.sleep(0.5)
    return failed


# ---- gathering ------------------------------------------------------------------------------
# The DIF curves of the codes, as shpb/dif.hpp defines them (docs/shpb.md §6). gather() checks
# them against the values each shpb run reported at its own rate, so the two cannot drift apart.
def dif_ceb_fip_1990(rate, fcs_pa):
    alpha = 1.0 / (5.0 + 9.0 * fcs_pa / 10e6)
    r = rate / 30e-6
    return r ** (1.026 * alpha) if rate <= 30.0 else 10 ** (6.156 * alpha - 2.0) * r ** (1.0 / 3.0)


def dif_fib_mc2010(rate):
    r = rate / 30e-6
    return r ** 0.014 if rate <= 30.0 else 0.012 * r ** (1.0 / 3.0)


def dif_tedesco_ross_1998(rate):
    lg = math.log10(rate)
    return max(1.0, 0.00965 * lg + 1.058) if rate <= 63.1 else min(2.5, 0.758 * lg - 0.289)


def read_json(path):
    with open(path) as f:
        return json.load(f)


def read_csv(path, x, y):
    with open(path, newline="") as f:
        rows = list(csv.DictReader(f))
    return [float(r[x]) for r in rows], [float(r[y]) for r in rows]


def gather(c, runs, out):
    rows = {}
    for r in runs:
        if r.kind == "specimen" or not r.done():
            continue
        res = read_json(os.path.join(r.dir, "results.json"))
        rows.setdefault(r.mix, {"static": None, "shpb": {}})
        if r.kind == "static":
            rows[r.mix]["static"] = res
        else:
            rows[r.mix]["shpb"][r.rate] = res
    mixes = [m["name"] for m in c["mixes"]]
    rate_names = [r["name"] for r in c["rates"]]
    summary = {"mixes": {}, "missing": [r.name for r in runs if not r.done()]}
    worst_code_mismatch = 0.0
    lines = ["| mix | f_cs [MPa] | E [GPa] | ε at f_cs [%] | rate | ε̇ [1/s] | peak [MPa] | ε at peak [%] | DIF | CEB 1990 | MC2010 | T&R 1998 | R before peak | equilibrium (R ≤ 5 %) |",
             "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for mix in mixes:
        d = rows.get(mix, {"static": None, "shpb": {}})
        st = d["static"]
        entry = {"static": None, "shpb": {}}
        if st:
            entry["static"] = {k: st.get(k) for k in ("ucs_pa", "youngs_modulus_pa", "poisson_ratio", "strain_at_peak")}
        for rn in rate_names:
            res = d["shpb"].get(rn)
            if not res:
                continue
            rate, fcs = res["strain_rate_per_s"], res["static_strength_pa"]
            for name, ours, theirs in (("CEB 1990", dif_ceb_fip_1990(rate, fcs), res["dif_ceb_fip_1990"]),
                                       ("MC2010", dif_fib_mc2010(rate), res["dif_fib_mc2010"]),
                                       ("T&R 1998", dif_tedesco_ross_1998(rate), res["dif_tedesco_ross_1998"])):
                worst_code_mismatch = max(worst_code_mismatch, abs(ours - theirs) / theirs)
            r_eq = res["max_equilibrium_r_before_peak"]
            entry["shpb"][rn] = {k: res.get(k) for k in ("strain_rate_per_s", "peak_stress_pa", "strain_at_peak", "dif",
                                                        "dif_ceb_fip_1990", "dif_fib_mc2010", "dif_tedesco_ross_1998",
                                                        "max_equilibrium_r_before_peak", "static_strength_pa")}
            entry["shpb"][rn]["equilibrium"] = r_eq is not None and r_eq <= 0.05
            lines.append(f"| {mix} | {fcs / 1e6:.2f} | {st['youngs_modulus_pa'] / 1e9 if st else float('nan'):.2f} | "
                         f"{100 * st['strain_at_peak'] if st else float('nan'):.3f} | {rn} | {rate:.1f} | "
                         f"{res['peak_stress_pa'] / 1e6:.2f} | {100 * res['strain_at_peak']:.3f} | {res['dif']:.3f} | "
                         f"{res['dif_ceb_fip_1990']:.3f} | {res['dif_fib_mc2010']:.3f} | {res['dif_tedesco_ross_1998']:.3f} | "
                         f"{r_eq:.3f} | {'yes' if r_eq <= 0.05 else '**no** (flagged)'} |")
        summary["mixes"][mix] = entry
    # The specimen at the end of each SHPB run (its specimen_history.csv, docs/measurements.md):
    # residual contact ratio, cracks and absorbed energy by interface (V14-V17 of docs/targets.md).
    # With the derived columns (docs/measurements.md §5): the core's ratio and the fragments (V18).
    lines += ["", "| mix | rate | ε̇ [1/s] | residual contact ratio | core | fragments | largest fragment [mass %] | cracks ITZ | cracks matrix | cracks fibre–matrix | absorbed total [J] | ITZ [J] | matrix [J] | fibre–matrix [J] | fibre [J] | kinetic at the end [J] |",
              "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for mix in mixes:
        for rn in rate_names:
            res = rows.get(mix, {"shpb": {}})["shpb"].get(rn)
            hist = os.path.join(out, mix, "shpb_" + rn, "specimen_history.csv")
            if not res or not os.path.exists(hist):
                continue
            with open(hist, newline="") as f:
                last = list(csv.DictReader(f))[-1]
            g = lambda k: float(last.get(k, "nan"))  # noqa: E731
            se = res.get("specimen_end", {})
            end = {"residual_contact_ratio": res["specimen"]["residual_contact_ratio"],
                   "residual_contact_ratio_core": se.get("residual_contact_ratio_core", float("nan")),
                   "fragments": se.get("fragments", float("nan")),
                   "largest_fragment_mass_fraction": se.get("largest_fragment_mass_fraction", float("nan")),
                   "cracks_itz": g("cracks_matrix-aggregate"), "cracks_matrix": g("cracks_matrix-matrix"),
                   "cracks_fiber_matrix": g("cracks_fiber-matrix"), "absorbed_total_j": g("absorbed_total_j"),
                   "absorbed_itz_j": g("absorbed_itz_j"), "absorbed_matrix_j": g("absorbed_matrix_j"),
                   "absorbed_fiber_matrix_j": g("absorbed_fiber_matrix_j"), "absorbed_fiber_j": g("absorbed_fiber_j"),
                   "kinetic_j": g("kinetic_j")}
            summary["mixes"][mix]["shpb"][rn]["end"] = end
            lines.append(f"| {mix} | {rn} | {res['strain_rate_per_s']:.1f} | {end['residual_contact_ratio']:.3f} | "
                         f"{end['residual_contact_ratio_core']:.3f} | {end['fragments']:.0f} | "
                         f"{100 * end['largest_fragment_mass_fraction']:.1f} | "
                         f"{end['cracks_itz']:.0f} | {end['cracks_matrix']:.0f} | {end['cracks_fiber_matrix']:.0f} | "
                         f"{end['absorbed_total_j']:.4g} | {end['absorbed_itz_j']:.4g} | {end['absorbed_matrix_j']:.4g} | "
                         f"{end['absorbed_fiber_matrix_j']:.4g} | {end['absorbed_fiber_j']:.4g} | {end['kinetic_j']:.3g} |")
    if worst_code_mismatch > 1e-9:
        sys.exit(f"campaign: the DIF code curves here differ from shpb/dif.hpp by {worst_code_mismatch:.3g} (relative)")
    summary["dif_code_curves_checked_against_runs"] = worst_code_mismatch
    table = "\n".join(lines) + "\n"
    if summary["missing"]:
        table += "\nNot finished: " + ", ".join(summary["missing"]) + "\n"
    write_atomically(os.path.join(out, "campaign.md"), f"# Campaign: {c.get('description', '')}\n\n" + table)
    write_atomically(os.path.join(out, "campaign.json"), json.dumps(summary, indent=1) + "\n")
    figures(c, runs, rows, out)
    print(table)


def figures(c, runs, rows, out):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    figdir = os.path.join(out, "figures")
    os.makedirs(figdir, exist_ok=True)
    mixes = [m["name"] for m in c["mixes"]]
    rate_names = [r["name"] for r in c["rates"]]
    by_id = {(r.mix, r.kind, r.rate): r for r in runs}

    def legend(ax):
        if ax.get_legend_handles_labels()[0]:
            ax.legend(fontsize=8)

    def save(fig, name):
        fig.tight_layout()
        path = os.path.join(figdir, name)
        fig.savefig(path + ".tmp.png", dpi=110)
        os.replace(path + ".tmp.png", path)
        plt.close(fig)

    fig, ax = plt.subplots(figsize=(5.5, 4))
    for mix in mixes:
        r = by_id[(mix, "static", None)]
        if r.done():
            e, s = read_csv(os.path.join(r.dir, "stress_strain.csv"), "axial_strain", "axial_stress_pa")
            ax.plot([100 * v for v in e], [v / 1e6 for v in s], label=mix)
    ax.set(xlabel="axial strain [%]", ylabel="axial stress [MPa]", title="quasi-static compression by fibre content")
    ax.grid(alpha=0.3)
    legend(ax)
    save(fig, "static_stress_strain.png")

    n = len(rate_names)
    fig, axes = plt.subplots(1, n, figsize=(3.3 * n, 3.4), sharey=True, squeeze=False)
    for ax, rn in zip(axes[0], rate_names):
        peak_strain = 0.0
        for mix in mixes:
            r = by_id[(mix, "shpb", rn)]
            if r.done():
                e, s = read_csv(os.path.join(r.dir, "history.csv"), "strain_three_wave", "stress_three_wave_pa")
                ax.plot([100 * v for v in e], [v / 1e6 for v in s], label=mix)
                peak_strain = max(peak_strain, rows[mix]["shpb"][rn]["strain_at_peak"])
        if peak_strain > 0:  # the peak and the softening after it, not the whole tail
            ax.set_xlim(0, 400 * peak_strain)
        ax.set(xlabel="strain [%]", title=f"rate {rn}")
        ax.grid(alpha=0.3)
    axes[0][0].set_ylabel("three-wave stress [MPa]")
    legend(axes[0][0])
    save(fig, "dynamic_stress_strain.png")

    fig, ax = plt.subplots(figsize=(6, 4.2))
    all_rates, fcs_all = [], []
    for mix in mixes:
        pts = [(res["strain_rate_per_s"], res["dif"], res["static_strength_pa"]) for res in rows.get(mix, {"shpb": {}})["shpb"].values()]
        pts.sort()
        if pts:
            ax.plot([p[0] for p in pts], [p[1] for p in pts], "o-", label=mix)
            all_rates += [p[0] for p in pts]
            fcs_all += [p[2] for p in pts]
    if all_rates:
        lo, hi = 0.8 * min(all_rates), 1.2 * max(all_rates)
        grid = [lo * (hi / lo) ** (k / 100) for k in range(101)]
        fcs = sum(fcs_all) / len(fcs_all)
        ax.plot(grid, [dif_ceb_fip_1990(x, fcs) for x in grid], "k-", lw=1, label=f"CEB 1990 (f_cs {fcs / 1e6:.0f} MPa)")
        ax.plot(grid, [dif_fib_mc2010(x) for x in grid], "k--", lw=1, label="fib MC2010")
        ax.plot(grid, [dif_tedesco_ross_1998(x) for x in grid], "k:", lw=1.2, label="Tedesco-Ross 1998")
    ax.set(xlabel="strain rate [1/s]", ylabel="DIF [-]", title="dynamic increase factor")
    ax.grid(alpha=0.3)
    legend(ax)
    save(fig, "dif_vs_rate.png")

    fig, (a1, a2) = plt.subplots(1, 2, figsize=(9, 3.6))
    for mix in mixes:
        pts = sorted((res["strain_rate_per_s"], res["peak_stress_pa"], res["strain_at_peak"])
                     for res in rows.get(mix, {"shpb": {}})["shpb"].values())
        if pts:
            a1.plot([p[0] for p in pts], [p[1] / 1e6 for p in pts], "o-", label=mix)
            a2.plot([p[0] for p in pts], [100 * p[2] for p in pts], "o-", label=mix)
    a1.set(xlabel="strain rate [1/s]", ylabel="peak stress [MPa]", title="peak stress")
    a2.set(xlabel="strain rate [1/s]", ylabel="strain at peak [%]", title="peak strain")
    for a in (a1, a2):
        a.grid(alpha=0.3)
    legend(a1)
    save(fig, "peak_vs_rate.png")


def write_slurm(c, runs, out, config_path):
    """Three job arrays, each after the one before succeeded (afterok): the specimens, the static
    tests, the SHPB runs. Each task runs `campaign.py CONFIG --out OUT --task ID`."""
    d = os.path.join(out, "slurm")
    os.makedirs(d, exist_ok=True)
    me = os.path.abspath(__file__)
    cfg, outa = os.path.abspath(config_path), os.path.abspath(out)
    stages = [(kind, [r.id for r in runs if r.kind == kind]) for kind in ("specimen", "static", "shpb")]
    for name, ids in stages:
        write_atomically(os.path.join(d, f"{name}.tasks"), "\n".join(map(str, ids)) + "\n")
        write_atomically(os.path.join(d, f"{name}.sbatch"), f"""#!/bin/bash
#SBATCH --job-name=sfrcdem-{name}
#SBATCH --array=1-{len(ids)}
#SBATCH --cpus-per-task=1
#SBATCH --output={d}/{name}-%A_%a.out
# One campaign run per array task (the run's id is line SLURM_ARRAY_TASK_ID of {name}.tasks).
# A task that is pre-empted (SIGTERM) checkpoints; requeue it and it resumes.
id=$(sed -n "${{SLURM_ARRAY_TASK_ID}}p" {d}/{name}.tasks)
exec {PYTHON} {me} {cfg} --out {outa} --task "$id"
""")
    write_atomically(os.path.join(d, "submit.sh"), f"""#!/bin/bash
# Submits the campaign as three job arrays, each after the one before succeeded; then gather the
# table and figures with: {PYTHON} {me} {cfg} --out {outa} --gather
set -euo pipefail
a=$(sbatch --parsable {d}/specimen.sbatch)
b=$(sbatch --parsable --dependency=afterok:$a {d}/static.sbatch)
sbatch --dependency=afterok:$b {d}/shpb.sbatch
""")
    print(f"wrote {d}/submit.sh and " + ", ".join(f"{n}.sbatch ({len(ids)} tasks)" for n, ids in stages))


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("config")
    ap.add_argument("--out", required=True)
    ap.add_argument("--jobs", type=int)
    ap.add_argument("--threads", type=int, default=1,
                    help="threads of each compression / shpb run (same results for any count; default 1)")
    ap.add_argument("--bin", default=os.path.join(ROOT, "build", "release", "examples"),
                    help="folder of the example programs (default build/release/examples)")
    g = ap.add_mutually_exclusive_group()
    g.add_argument("--plan", action="store_true")
    g.add_argument("--task", type=int)
    g.add_argument("--slurm", action="store_true")
    g.add_argument("--gather", action="store_true")
    ap.add_argument("--run-figures", action="store_true", help="also every run's own figures (plot_run.py)")
    args = ap.parse_args()
    try:
        c = read_config(args.config)
    except ConfigError as e:
        sys.exit(f"campaign: {e}")
    out = args.out
    os.makedirs(out, exist_ok=True)
    runs = plan(c, out)
    jobs = args.jobs or c.get("jobs", 1)
    if args.jobs is not None and args.jobs < 1:
        sys.exit("campaign: --jobs must be >= 1")
    if args.threads < 1:
        sys.exit("campaign: --threads must be >= 1")
    if args.plan:
        for r in runs:
            deps = ",".join(str(d) for d in r.deps) or "-"
            print(f"{r.id:3d}  {r.kind:8s} {r.name:28s} needs {deps:8s} {r.state()}")
        return
    if args.slurm:
        write_slurm(c, runs, out, args.config)
        return
    if args.task is not None:
        if not 0 <= args.task < len(runs):
            sys.exit(f"campaign: --task {args.task} is not a run (0..{len(runs) - 1})")
        r = runs[args.task]
        missing = [runs[d].name for d in r.deps if not runs[d].done()]
        if missing:
            sys.exit(f"campaign: {r.name} needs {', '.join(missing)} first")
        failed = [] if r.done() else execute(runs, [r.id], 1, args.bin, args.threads)
        sys.exit(1 if failed else 0)
    if not args.gather:
        todo = [r.id for r in runs if not r.done()]
        for p in ("build_specimen", "compression", "shpb"):
            if not os.access(os.path.join(args.bin, p), os.X_OK):
                sys.exit(f"campaign: {os.path.join(args.bin, p)} is missing: build the examples first "
                         "(cmake --preset release && cmake --build --preset release)")
        failed = execute(runs, todo, jobs, args.bin, args.threads)
        if failed:
            print(f"campaign: {len(failed)} runs failed or were not run: {', '.join(r.name for r in failed)}",
                  file=sys.stderr)
    gather(c, runs, out)
    if args.run_figures:
        for r in runs:
            if r.kind != "specimen" and r.done():
                subprocess.run([PYTHON, os.path.join(ROOT, "scripts", "plot_run.py"), r.dir], check=True,
                               stdout=subprocess.DEVNULL)
    if not args.gather and failed:
        sys.exit(1)


if __name__ == "__main__":
    main()
