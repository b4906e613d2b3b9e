#!/usr/bin/env bash
# The campaign driver end to end (docs/campaign.md) on tests/examples/campaign_tiny.json:
#  1. SIGTERM to the driver while an SHPB run is going: exit 143, the running programs stop at a
#     step boundary and checkpoint;
#  2. the same command again finishes every run (the interrupted one with --resume), writes the
#     two tables with one row per mix and rate, and every figure;
#  3. --plan lists every run done, --slurm writes the job arrays, a bad config names its JSON path.
# Usage: campaign.sh CAMPAIGN_PY CONFIG BINDIR WORKDIR
set -euo pipefail
py=$1 config=$2 bin=$3 work=$4
rm -rf "$work"
mkdir -p "$work"
run() { /usr/bin/python3 "$py" "$config" --out "$work/out" --bin "$bin" "$@"; }

/usr/bin/python3 "$py" "$config" --out "$work/out" --bin "$bin" > "$work/first.log" 2>&1 &
driver=$!  # the driver itself (not a subshell), so the signal reaches it
for _ in $(seq 1 600); do  # until an SHPB run has been going for a moment (at most 5 min)
  if compgen -G "$work/out/*/shpb_*/run.log" > /dev/null; then break; fi
  sleep 0.5
done
sleep 3
kill -TERM "$driver"
set +e
wait "$driver"
rc=$?
set -e
cat "$work/first.log"
[ "$rc" -eq 143 ] || { echo "campaign.sh: the driver exited $rc after SIGTERM, expected 143" >&2; exit 1; }
grep -q "stopped by signal 15" "$work/first.log" || { echo "campaign.sh: no stop message" >&2; exit 1; }
checkpoints=$(find "$work/out" -name checkpoint.bin | wc -l)
echo "campaign.sh: $checkpoints checkpoint(s) left by the stop"
[ "$checkpoints" -ge 1 ] || { echo "campaign.sh: SIGTERM left no checkpoint" >&2; exit 1; }

run > "$work/second.log" 2>&1 || { cat "$work/second.log"; echo "campaign.sh: the second run failed" >&2; exit 1; }
cat "$work/second.log"
grep -l -- "--resume" "$work"/out/*/*/run.log > /dev/null || { echo "campaign.sh: no run resumed" >&2; exit 1; }
[ "$(find "$work/out" -name checkpoint.bin | wc -l)" -eq 0 ] || { echo "campaign.sh: checkpoints left after the end" >&2; exit 1; }
for d in SFRC0/specimen SFRC0/static SFRC0/shpb_low SFRC0/shpb_high SFRC1/specimen SFRC1/static SFRC1/shpb_low SFRC1/shpb_high; do
  [ -s "$work/out/$d/results.json" ] || { echo "campaign.sh: $d has no results.json" >&2; exit 1; }
done
rows=$(grep -c '^| SFRC' "$work/out/campaign.md")  # one per mix and rate in each of the two tables
[ "$rows" -eq 8 ] || { echo "campaign.sh: campaign.md has $rows rows, expected 8" >&2; exit 1; }
for f in static_stress_strain.png dynamic_stress_strain.png dif_vs_rate.png peak_vs_rate.png; do
  [ -s "$work/out/figures/$f" ] || { echo "campaign.sh: figure $f missing" >&2; exit 1; }
done

[ "$(run --plan | grep -c ' done$')" -eq 8 ] || { echo "campaign.sh: --plan does not list 8 done runs" >&2; exit 1; }
run --slurm > /dev/null
for f in submit.sh specimen.sbatch static.sbatch shpb.sbatch specimen.tasks static.tasks shpb.tasks; do
  [ -s "$work/out/slurm/$f" ] || { echo "campaign.sh: slurm/$f missing" >&2; exit 1; }
done
[ "$(wc -l < "$work/out/slurm/shpb.tasks")" -eq 4 ] || { echo "campaign.sh: the SHPB array should hold 4 runs" >&2; exit 1; }

/usr/bin/python3 - "$config" "$work/bad.json" <<'PY'
import json, sys
c = json.load(open(sys.argv[1]))
c["mixes"][1]["fiber_volume_fraction"] = -0.01
json.dump(c, open(sys.argv[2], "w"))
PY
set +e
msg=$(/usr/bin/python3 "$py" "$work/bad.json" --out "$work/bad" --bin "$bin" 2>&1)
rc=$?
set -e
[ "$rc" -ne 0 ] && [[ $msg == *"config.mixes[1].fiber_volume_fraction"* ]] ||
  { echo "campaign.sh: a negative fibre fraction was not refused by name: $msg" >&2; exit 1; }
echo "campaign.sh: stop, resume, table, figures, plan, slurm and config errors all as expected"
