#!/usr/bin/env bash
# An example program sent SIGTERM mid-run writes its checkpoint, exits with 143 (128 + 15) and
# says where the checkpoint is; run again with --resume it ends with the results of an
# uninterrupted run, bit for bit.   Usage: signal_resume.sh EXE CONFIG WORK_DIR KEY...
set -euo pipefail
exe=$1 config=$2 work=$3
shift 3
rm -rf "$work" && mkdir -p "$work"
# The program saves DIR/specimen.json once the specimen is built, just before the test (and its
# signal handler) starts: wait for it (or for the program to end), so a loaded machine that
# slows the build cannot move the signal into it.
wait_for_specimen() {  # DIR PID
  while [ ! -e "$1/specimen.json" ] && kill -0 "$2" 2> /dev/null; do sleep 0.05; done
}
"$exe" "$config" --out "$work/whole" --quiet &
pid=$!
wait_for_specimen "$work/whole" "$pid"
start=$(date +%s.%N)
wait "$pid"
end=$(date +%s.%N)
# The signal at about 40 % of the uninterrupted test's wall time, counted from its start.
delay=$(awk -v a="$start" -v b="$end" 'BEGIN { printf "%.2f", 0.4 * (b - a) }')
"$exe" "$config" --out "$work/cut" --quiet 2> "$work/cut.err" &
pid=$!
wait_for_specimen "$work/cut" "$pid"
sleep "$delay"
kill -TERM "$pid"
rc=0
wait "$pid" || rc=$?
cat "$work/cut.err"
[ "$rc" -eq 143 ] || { echo "exit code $rc after SIGTERM, expected 143"; exit 1; }
grep -q "stopped by SIGTERM" "$work/cut.err" || { echo "stderr does not say it was stopped by SIGTERM"; exit 1; }
grep -q "checkpoint written to $work/cut/checkpoint.bin" "$work/cut.err" || { echo "stderr does not name the checkpoint"; exit 1; }
[ ! -e "$work/cut/results.json" ] || { echo "an interrupted run wrote results.json"; exit 1; }
"$exe" "$config" --out "$work/cut" --quiet --resume
[ ! -e "$work/cut/checkpoint.bin" ] || { echo "the finished run left its checkpoint"; exit 1; }
# VTK frames (config.vtk): the resumed run's series is the uninterrupted one's, file for file.
if [ -d "$work/whole/vtk" ]; then
  diff -r "$work/whole/vtk" "$work/cut/vtk" > /dev/null || { echo "the resumed run's VTK series differs"; exit 1; }
  echo "VTK series equal: $(ls "$work/whole/vtk" | wc -l) files"
fi
/usr/bin/python3 - "$work/whole/results.json" "$work/cut/results.json" "$@" <<'PY'
import json, sys
a, b = (json.load(open(p)) for p in sys.argv[1:3])
def get(d, k):
    for part in k.split("."):
        d = d[part]
    return d
bad = [k for k in sys.argv[3:] if get(a, k) != get(b, k)]
if bad:
    sys.exit("resumed run differs from the uninterrupted one in " + ", ".join(f"{k}: {get(a, k)} vs {get(b, k)}" for k in bad))
assert b["resumed"] is True
print("resumed run equals the uninterrupted one in", ", ".join(sys.argv[3:]))
PY
