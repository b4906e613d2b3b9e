#!/usr/bin/env bash
# SFRC0–3 in quasi-static uniaxial compression at the study's size (37 mm x 75 mm), with the
# calibrated groups: builds each specimen (examples/configs/specimen_study_37x75_sfrc<k>.json),
# runs examples/compression on it (examples/configs/compression_study_37x75.json) and writes
# the comparison table and figures (scripts/static_sfrc_report.py -> docs/static_sfrc.md).
# Resumable: a specimen or a test whose results.json exists is not run again, and a test stopped
# midway resumes from its checkpoint. Hours on one core;
# the mixes run JOBS at a time (default 2), each test on THREADS threads (default 1; the same bits
# for any count); MIXES picks some of them (default "0 1 2 3"); the report covers the mixes
# finished so far. Usage: [MIXES="1 2"] [THREADS=2] bash scripts/static_sfrc.sh [OUT] [JOBS]
set -euo pipefail
cd "$(dirname "$0")/.."
out=${1:-out/static_sfrc}
jobs=${2:-2}
bin=build/release/examples
[ -x "$bin/compression" ] && [ -x "$bin/build_specimen" ] || {
  bash scripts/install-deps.sh
  cmake --preset release
  cmake --build --preset release -j "$(nproc)" --target build_specimen compression
}
one() {
  local k=$1 dir="$out/sfrc$1"
  mkdir -p "$dir"
  if [ ! -f "$dir/specimen/results.json" ]; then
    "$bin/build_specimen" "examples/configs/specimen_study_37x75_sfrc$k.json" --out "$dir/specimen" 2> "$dir/build.log"
  fi
  if [ ! -f "$dir/compression/results.json" ]; then
    /usr/bin/python3 - "$dir" <<'PY'
import json, sys
d = sys.argv[1]
c = json.load(open("examples/configs/compression_study_37x75.json"))
c["specimen_file"] = d + "/specimen/specimen.json"
# The shipped table itself (not the copy compiled into the binary), so a run always tests
# data/calibrated_groups.json as it is in the tree.
c["groups"] = json.load(open("data/calibrated_groups.json"))
json.dump(c, open(d + "/compression.json", "w"), indent=1)
PY
    # A checkpoint every 10 min; an interrupted test (SIGTERM, or a killed job) goes on from it.
    local resume=()
    [ -f "$dir/compression/checkpoint.bin" ] && resume=(--resume)
    "$bin/compression" "$dir/compression.json" --out "$dir/compression" --threads "${THREADS:-1}" \
      --checkpoint-every 600 "${resume[@]}" \
      2>> "$dir/compression.log"
  fi
  echo "sfrc$k done"
}
pids=()
for k in ${MIXES:-0 1 2 3}; do
  one "$k" & pids+=($!)
  while [ "$(jobs -rp | wc -l)" -ge "$jobs" ]; do sleep 5; done
done
wait "${pids[@]}"
/usr/bin/python3 scripts/static_sfrc_report.py "$out"
