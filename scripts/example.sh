#!/usr/bin/env bash
# Installs missing Debian packages, builds in Release and runs the main example: a split
# Hopkinson pressure bar test on a small bonded mortar specimen (examples/shpb; about a minute).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-deps.sh
cmake --preset release
cmake --build --preset release -j "$(nproc)" --target shpb
./build/release/examples/shpb "$@"
