#!/usr/bin/env bash
# The plot command of docs/measurements.md §3 on the outputs of the small compression and SHPB
# examples of the suite: every figure is written and is a non-empty PNG.
# Usage: plot_run.sh SCRIPT OUT RUN_DIR...
set -euo pipefail
script=$1 out=$2
shift 2
figures=(stress_strain.png cracks.png energy_kinds.png energy_phases.png energy_crack_stress.png residual_contacts.png fiber_stress.png
         fragments.png damage_section.png)
for run in "$@"; do
  dest="$out/$(basename "$run")"
  rm -rf "$dest"
  /usr/bin/python3 "$script" "$run" --out "$dest"
  for f in "${figures[@]}"; do
    [ -s "$dest/$f" ] || { echo "plot_run: $dest/$f missing or empty" >&2; exit 1; }
    [ "$(head -c 8 "$dest/$f" | od -An -tx1 | tr -d ' \n')" = "89504e470d0a1a0a" ] ||
      { echo "plot_run: $dest/$f is not a PNG" >&2; exit 1; }
  done
  left=$(find "$dest" -name '*.tmp.png' | wc -l)
  [ "$left" -eq 0 ] || { echo "plot_run: temporary files left in $dest" >&2; exit 1; }
  echo "plot_run: $run -> ${#figures[@]} figures in $dest"
done
