#!/usr/bin/python3
"""Figures of one run from its output folder: examples/compression or examples/shpb
(docs/measurements.md §3).

    /usr/bin/python3 scripts/plot_run.py DIR [--out FIGDIR]

Reads DIR/specimen_history.csv (both tests), and DIR/stress_strain.csv (compression) or
DIR/history.csv (shpb: the three-wave stress and strain). Writes into FIGDIR (default DIR):

    stress_strain.png        axial stress against axial strain
    cracks.png               cracks by interface (ITZ, matrix, fibre-matrix, ...) against strain
                             (compression) or time (SHPB), with tensile and shear parts
    energy_kinds.png         the ledger by kind: kinetic, strain, bond strain, slip, dashpot,
                             softening, broken bonds, local damping, and the work put in
    energy_phases.png        the absorbed energy by phase: total, ITZ, matrix, fibre-matrix,
                             fibre, other (docs/study.md §8)
    energy_crack_stress.png  stress, cracks and strain energy on one axis, each over its
                             maximum (the study's Fig. 29)
    residual_contacts.png    contacts at the end over contacts at the start, by group, in all and
                             in the central core
    fiber_stress.png         axial stress of the fibre bonds at the end (DIR/fiber_bonds.csv) by
                             fibre class (along / across the load, edge / centre), and the mean
                             stress of fibres along and across the load through the test (Fig. 26)
    fragments.png            fragment masses at the end (DIR/fragments.csv) and the fragment count
                             through the test
    damage_section.png       the damage map of the middle section (DIR/damage_section.csv; the
                             study's Figs 17, 21)

Prints the names it wrote. Needs Debian's python3-matplotlib (run with /usr/bin/python3).
"""
import argparse
import csv
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

FIGURES = ["stress_strain.png", "cracks.png", "energy_kinds.png", "energy_phases.png",
           "energy_crack_stress.png", "residual_contacts.png", "fiber_stress.png", "fragments.png",
           "damage_section.png"]
INTERFACES = [("matrix-aggregate", "ITZ"), ("matrix-matrix", "matrix"), ("fiber-matrix", "fibre-matrix"),
              ("fiber-fiber", "fibre"), ("fiber-aggregate", "fibre-aggregate"),
              ("aggregate-aggregate", "aggregate-aggregate")]


def read_columns(path):
    """CSV with a header row -> {column name: [float]} (names kept as written, '-' included)."""
    with open(path, newline="") as f:
        rows = list(csv.DictReader(f))
    if not rows:
        sys.exit(f"plot_run: {path} has no rows")
    return {name: [float(r[name]) for r in rows] for name in rows[0]}


def label_of(group):
    return dict(INTERFACES).get(group, group)


def groups_in(history):
    # Contact groups have bonds_, contacts_ and cracks_ columns (bonds_core is the core's count).
    return [c[len("bonds_"):] for c in history if c.startswith("bonds_") and "cracks_" + c[len("bonds_"):] in history]


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("dir")
    ap.add_argument("--out", help="folder for the PNGs (default: DIR)")
    args = ap.parse_args()
    out = args.out or args.dir
    os.makedirs(out, exist_ok=True)
    hist_path = os.path.join(args.dir, "specimen_history.csv")
    if not os.path.exists(hist_path):
        sys.exit(f"plot_run: {hist_path} is missing (written by examples/compression and examples/shpb)")
    h = read_columns(hist_path)

    compression = os.path.exists(os.path.join(args.dir, "stress_strain.csv"))
    if compression:
        curve = read_columns(os.path.join(args.dir, "stress_strain.csv"))
        strain, stress = curve["axial_strain"], curve["axial_stress_pa"]
        x, xlabel = [100 * e for e in h["axial_strain"]], "axial strain [%]"
        h_stress = h["axial_stress_pa"]
        title = "uniaxial compression"
    else:
        waves = read_columns(os.path.join(args.dir, "history.csv"))
        strain, stress = waves["strain_three_wave"], waves["stress_three_wave_pa"]
        t0 = h["time_s"][0]
        x, xlabel = [1e6 * (t - t0) for t in h["time_s"]], "time since the DEM start [µs]"
        # Platen stress at the history's rows: the mean of the two platen forces over the section.
        area = None
        results = os.path.join(args.dir, "results.json")
        if os.path.exists(results):
            import json
            area = json.load(open(results)).get("specimen", {}).get("area_m2")
        h_stress = [0.5 * (a + b) / area if area else 0.5 * (a + b)
                    for a, b in zip(h["force_incident_n"], h["force_transmitted_n"])]
        title = "SHPB"
    groups = groups_in(h)
    written = []

    def save(fig, name):
        fig.tight_layout()
        path = os.path.join(out, name)
        fig.savefig(path + ".tmp.png", dpi=110)
        os.replace(path + ".tmp.png", path)  # a figure is either the old one or the new one
        plt.close(fig)
        written.append(name)

    fig, ax = plt.subplots(figsize=(5.5, 4))
    ax.plot([100 * e for e in strain], [s / 1e6 for s in stress])
    ax.set_xlabel("axial strain [%]")
    ax.set_ylabel("axial stress [MPa]")
    ax.set_title(title + (" (three-wave)" if not compression else ""))
    ax.grid(alpha=0.3)
    save(fig, "stress_strain.png")

    fig, ax = plt.subplots(figsize=(5.5, 4))
    for g in groups:
        if max(h["cracks_" + g]) <= 0:
            continue
        line, = ax.plot(x, h["cracks_" + g], label=label_of(g))
        ax.plot(x, h["cracks_" + g + "_tension"], ls="--", lw=0.8, color=line.get_color())
        ax.plot(x, h["cracks_" + g + "_shear"], ls=":", lw=0.8, color=line.get_color())
    ax.set_xlabel(xlabel)
    ax.set_ylabel("cracks (broken bonds); -- tension, : shear")
    ax.set_title("cracks by interface")
    ax.grid(alpha=0.3)
    if ax.lines:
        ax.legend()
    save(fig, "cracks.png")

    fig, ax = plt.subplots(figsize=(6, 4))
    inputs = [a + b + c for a, b, c in zip(h["initial_j"], h["boundary_work_j"], h["body_work_j"])]
    ax.plot(x, inputs, color="k", lw=1.5, label="work put in")
    for col, name in [("kinetic_j", "kinetic"), ("strain_j", "strain (linear)"), ("bond_strain_j", "bond strain"),
                      ("slip_j", "slip"), ("dashpot_j", "dashpot"), ("softening_j", "softening"),
                      ("broken_j", "broken bonds"), ("local_damping_j", "local damping")]:
        if max(abs(v) for v in h[col]) > 0:
            ax.plot(x, h[col], label=name)
    ax.set_xlabel(xlabel)
    ax.set_ylabel("energy [J]")
    ax.set_title("energy by kind")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    save(fig, "energy_kinds.png")

    fig, ax = plt.subplots(figsize=(6, 4))
    for col, name in [("absorbed_total_j", "total"), ("absorbed_itz_j", "ITZ"), ("absorbed_matrix_j", "matrix"),
                      ("absorbed_fiber_matrix_j", "fibre-matrix interface"), ("absorbed_fiber_j", "fibre"),
                      ("absorbed_other_j", "other")]:
        ax.plot(x, h[col], label=name, lw=1.8 if col == "absorbed_total_j" else 1.2)
    ax.set_xlabel(xlabel)
    ax.set_ylabel("absorbed energy [J]")
    ax.set_title("absorbed energy by phase")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    save(fig, "energy_phases.png")

    fig, ax = plt.subplots(figsize=(6, 4))
    cracks = [sum(h["cracks_" + g][i] for g in groups) for i in range(len(x))]
    for values, name in [(h_stress, "stress"), (cracks, "cracks"), (h["total_strain_j"], "strain energy")]:
        top = max(abs(v) for v in values)
        ax.plot(x, [v / top if top > 0 else 0.0 for v in values], label=f"{name} (max {top:.3g})")
    ax.set_xlabel(xlabel)
    ax.set_ylabel("over its maximum [-]")
    ax.set_title("energy, cracks and stress")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    save(fig, "energy_crack_stress.png")

    fig, ax = plt.subplots(figsize=(6, 4))
    names, ratios = ["all"], [h["contacts"][-1] / h["contacts"][0] if h["contacts"][0] > 0 else 0.0]
    if "contacts_core" in h and h["contacts_core"][0] > 0:
        names.append("core")
        ratios.append(h["contacts_core"][-1] / h["contacts_core"][0])
    for g in groups:
        if h["contacts_" + g][0] > 0:
            names.append(label_of(g))
            ratios.append(h["contacts_" + g][-1] / h["contacts_" + g][0])
    ax.bar(names, ratios)
    ax.axhline(1.0, color="k", lw=0.8)
    ax.set_ylabel("contacts at the end / at the start [-]")
    ax.set_title("residual contact ratio")
    ax.tick_params(axis="x", labelrotation=30)
    save(fig, "residual_contacts.png")

    def read_rows(name):
        path = os.path.join(args.dir, name)
        if not os.path.exists(path):
            return None
        with open(path, newline="") as f:
            return [{k: float(v) for k, v in r.items()} for r in csv.DictReader(f)]

    def empty(ax, text):
        ax.text(0.5, 0.5, text, ha="center", va="center", transform=ax.transAxes)
        ax.set_axis_off()

    fig, (ax, bx) = plt.subplots(1, 2, figsize=(10, 4))
    bonds = read_rows("fiber_bonds.csv")
    if bonds:
        classes = [("along, edge", 1, 1), ("along, centre", 1, 0), ("across, edge", 0, 1), ("across, centre", 0, 0)]
        data, labels = [], []
        for name, along, edge in classes:
            v = [b["axial_stress_pa"] / 1e6 for b in bonds if b["along"] == along and b["edge"] == edge]
            if v:
                data.append(v)
                labels.append(f"{name} ({len(v)})")
        ax.hist(data, bins=30, label=labels, histtype="step")
        ax.axvline(0.0, color="k", lw=0.8)
        ax.set_xlabel("fibre axial stress at the end [MPa] (tension +)")
        ax.set_ylabel("fibre bonds")
        ax.legend(fontsize=8)
        ax.set_title("fibre stress by class")
    else:
        empty(ax, "no fibre bonds")
    if "fiber_stress_along_mean_pa" in h:
        bx.plot(x, [v / 1e6 for v in h["fiber_stress_along_mean_pa"]], label="along the load")
        bx.plot(x, [v / 1e6 for v in h["fiber_stress_across_mean_pa"]], label="across the load")
        bx.axhline(0.0, color="k", lw=0.8)
        bx.set_xlabel(xlabel)
        bx.set_ylabel("mean fibre axial stress [MPa]")
        bx.grid(alpha=0.3)
        bx.legend(fontsize=8)
    else:
        empty(bx, "no fibres")
    save(fig, "fiber_stress.png")

    fig, (ax, bx) = plt.subplots(1, 2, figsize=(10, 4))
    frags = read_rows("fragments.csv")
    if frags:
        ax.loglog([f["rank"] + 1 for f in frags], [f["mass_fraction"] for f in frags], "o", ms=3)
        ax.set_xlabel("fragment rank (largest first)")
        ax.set_ylabel("mass fraction [-]")
        ax.set_title(f"{len(frags)} fragments at the end")
        ax.grid(alpha=0.3, which="both")
    else:
        empty(ax, "no fragments.csv")
    if "fragments" in h:
        bx.plot(x, h["fragments"], label="fragments")
        bx.plot(x, h["fragments_single_body"], label="single bodies")
        bx.set_xlabel(xlabel)
        bx.set_ylabel("count")
        bx.grid(alpha=0.3)
        bx.legend(fontsize=8)
    else:
        empty(bx, "no fragment column")
    save(fig, "fragments.png")

    fig, ax = plt.subplots(figsize=(5, 4.3))
    cells = read_rows("damage_section.csv")
    if cells:
        n = int(round(len(cells) ** 0.5))
        grid = [[cells[r * n + c]["damage"] for c in range(n)] for r in range(n)]
        half = abs(cells[0]["x_m"]) + 0.5 * abs(cells[1]["x_m"] - cells[0]["x_m"])
        im = ax.imshow(grid, origin="lower", extent=[-1e3 * half, 1e3 * half, -1e3 * half, 1e3 * half],
                       vmin=0.0, vmax=1.0, cmap="magma_r")
        fig.colorbar(im, ax=ax, label="broken / all bonds [-]")
        ax.set_xlabel("x [mm]")
        ax.set_ylabel("y [mm]")
        ax.set_title("damage of the middle section")
    else:
        empty(ax, "no damage_section.csv")
    save(fig, "damage_section.png")

    for name in written:
        print(os.path.join(out, name))


if __name__ == "__main__":
    main()
