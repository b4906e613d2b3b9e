#!/usr/bin/env bash
# Installs missing Debian packages, builds in Release and runs the whole default test suite
# (everything but the long 'validation' label).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-deps.sh
cmake --preset release
cmake --build --preset release -j "$(nproc)"
ctest --preset release
