#!/usr/bin/env bash
# The README's test command: install, build, run every test with ctest.
set -euo pipefail
cd "$(dirname "$0")/.."
bash deploy/build.sh
cd build
ctest --output-on-failure -j 2 --timeout 600
