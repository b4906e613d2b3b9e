#!/usr/bin/env bash
# Installs missing Debian packages, builds in Release and runs the main example.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-deps.sh
cmake --preset release
cmake --build --preset release -j "$(nproc)" --target settle
./build/release/examples/settle "$@"
