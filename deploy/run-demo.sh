#!/usr/bin/env bash
# The README's demo command: install, build, run the local demo.
set -euo pipefail
cd "$(dirname "$0")/.."
bash deploy/build.sh
exec build/tools/pomnet demo --out build/demo "$@"
