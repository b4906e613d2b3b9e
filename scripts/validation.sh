#!/usr/bin/env bash
# The long validation runs (CTest label 'validation'); results are recorded in docs/validation.md.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-deps.sh
cmake --preset release
cmake --build --preset release -j "$(nproc)"
ctest --preset validation
