#!/usr/bin/env bash
# Installs missing Debian packages, builds in Release and runs the main example: a split
# Hopkinson pressure bar test on a small calibrated SFRC1 disc, with the static strength of its
# mix from the quasi-static compression test (examples/shpb; a few minutes).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-deps.sh
cmake --preset release
cmake --build --preset release -j "$(nproc)" --target shpb
./build/release/examples/shpb "$@"
