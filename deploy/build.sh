#!/usr/bin/env bash
# Installs the dependencies and builds pomnet into build/ (Ninja, two jobs).
# With CI=true, warnings are errors. Extra arguments go to cmake's configure.
set -euo pipefail
cd "$(dirname "$0")/.."
bash deploy/install-deps.sh
werror=OFF
[[ "${CI:-}" == "true" ]] && werror=ON
cmake -S . -B build -G Ninja -DPOMNET_WERROR="$werror" "$@" >/dev/null
cmake --build build -j "${POMNET_JOBS:-2}"
