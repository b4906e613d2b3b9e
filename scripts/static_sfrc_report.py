#!/usr/bin/python3
"""SFRC0-3 static compression: the comparison table (markdown, stdout and OUT/table.md) and the
figures docs/figures/static_sfrc_curves.png and static_sfrc_cracks.png from the runs of
scripts/static_sfrc.sh. Needs Debian's python3-matplotlib (run with /usr/bin/python3).
With all four mixes the figures go to docs/figures, with fewer to OUT (FIGURE_DIR overrides).
Usage: /usr/bin/python3 scripts/static_sfrc_report.py OUT [FIGURE_DIR]"""
import csv
import json
import os
import sys

out = sys.argv[1]
figdir = sys.argv[2] if len(sys.argv) > 2 else None
runs = []
for k in range(4):
    d = os.path.join(out, f"sfrc{k}", "compression")
    if not os.path.exists(os.path.join(d, "results.json")):
        continue
    r = json.load(open(os.path.join(d, "results.json")))
    rows = list(csv.DictReader(open(os.path.join(d, "stress_strain.csv"))))
    runs.append((k, r, rows))
if not runs:
    sys.exit("no runs under " + out)

study_gain = {1: 12.6, 2: 26.7, 3: 38.0}
ucs0 = next((r["ucs_pa"] for k, r, _ in runs if k == 0), None)
lines = ["| mix | particles | bonds | E [GPa] | ν | UCS [MPa] | ε at peak [%] | UCS gain over SFRC0 (study) | "
         "ITZ broken at 0.25 % | bonds broken before 10 % of peak | first cracks (group at 1 % of the bonds broken) | wall [min] |",
         "|---|---|---|---|---|---|---|---|---|---|---|---|"]
for k, r, rows in runs:
    gain = "—" if k == 0 or ucs0 is None else f"{100 * (r['ucs_pa'] / ucs0 - 1):+.1f} % ({study_gain[k]:+.1f} %)"
    itz = r.get("itz_broken_fraction")
    total = r.get("bonds_initial_total") or sum(r["bonds_initial"].values())
    first = "—"
    groups = [c[len("cracks_"):] for c in rows[0] if c.startswith("cracks_")]
    for row in rows:
        n = sum(int(row["cracks_" + g]) for g in groups)
        if n >= 0.01 * total:
            first = ", ".join(f"{g} {row['cracks_' + g]}" for g in groups if int(row["cracks_" + g]) > 0)
            break
    wall = r["wall_time_s"]["total"] / 60 if isinstance(r.get("wall_time_s"), dict) else float("nan")
    if itz is None:  # the test ended before 0.25 %: the ITZ fraction at its end instead
        last = rows[-1]
        g = "matrix-aggregate"
        lost = int(last["cracks_" + g])
        left = int(last["bonds_" + g]) if "bonds_" + g in last else 0
        itz_text = (f"— (ended at {100 * float(last['axial_strain']):.3f} %: {100 * lost / (lost + left):.1f} % there)"
                    if lost + left > 0 else "n/a")
    else:
        itz_text = f"{100 * itz:.1f} %"
    lines.append(f"| SFRC{k} | {r['particles']} | {total} | {r['youngs_modulus_pa'] / 1e9:.2f} | {r['poisson_ratio']:.3f} | "
                 f"{r['ucs_pa'] / 1e6:.2f} | {100 * r['strain_at_peak']:.3f} | {gain} | "
                 f"{itz_text} | {r.get('bonds_broken_before_10_percent_of_peak', 'n/a')} | "
                 f"{first} | {wall:.1f} |")
table = "\n".join(lines) + "\n"
print(table)
open(os.path.join(out, "table.md"), "w").write(table)

import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt

# The committed figures (docs/figures) show all four mixes: a report over fewer draws its figures
# beside its runs instead, unless a folder is named.
if figdir is None:
    figdir = "docs/figures" if len(runs) == 4 else out
os.makedirs(figdir, exist_ok=True)
fig, ax = plt.subplots(figsize=(6, 4))
for k, r, rows in runs:
    ax.plot([100 * float(x["axial_strain"]) for x in rows], [float(x["axial_stress_pa"]) / 1e6 for x in rows],
            label=f"SFRC{k}")
ax.set_xlabel("axial strain [%]")
ax.set_ylabel("axial stress [MPa]")
ax.set_title("Quasi-static compression, 37 mm x 75 mm, calibrated groups")
ax.grid(alpha=0.3)
ax.legend()
fig.tight_layout()
fig.savefig(os.path.join(figdir, "static_sfrc_curves.png"), dpi=120)

fig, axes = plt.subplots(1, len(runs), figsize=(3.2 * len(runs), 3.4), sharey=True, squeeze=False)
for ax, (k, r, rows) in zip(axes[0], runs):
    strain = [100 * float(x["axial_strain"]) for x in rows]
    for g, name in (("matrix-aggregate", "ITZ"), ("matrix-matrix", "matrix"), ("fiber-matrix", "fibre-matrix")):
        if "cracks_" + g in rows[0]:
            ax.plot(strain, [int(x["cracks_" + g]) for x in rows], label=name)
    ax.set_title(f"SFRC{k}")
    ax.set_xlabel("axial strain [%]")
    ax.grid(alpha=0.3)
axes[0][0].set_ylabel("cracks (broken bonds)")
axes[0][0].legend()
fig.tight_layout()
fig.savefig(os.path.join(figdir, "static_sfrc_cracks.png"), dpi=120)
print("wrote", os.path.join(figdir, "static_sfrc_curves.png"), "and static_sfrc_cracks.png")
