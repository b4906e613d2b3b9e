#!/usr/bin/env bash
# The default test suite under AddressSanitizer + UndefinedBehaviorSanitizer: the `debug` preset
# (-O1 -g1, -fsanitize=address,undefined, every report fatal) in build/debug, then every test but
# the `validation` label (test preset `sanitize`). A second command beside scripts/test.sh, not
# part of .ci/run: the instrumented suite takes several times the Release suite's time.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-deps.sh
cmake --preset debug
cmake --build --preset debug -j "$(nproc)"
ctest --preset sanitize
