#!/bin/sh
# ctest: the independent Node reader (mcap_node_reader.mjs) on a file that
# record_dds_test records. Exit 77 (skip) when node/npm are missing or the
# npm packages cannot be installed (no network).
# usage: node_reader_test.sh RECORD_DDS_TEST_EXE WORK_DIR SCRIPT_DIR
set -u
test_exe=$1; work=$2; src=$3
command -v node >/dev/null 2>&1 || { echo "SKIP: node not found"; exit 77; }
command -v npm >/dev/null 2>&1 || { echo "SKIP: npm not found"; exit 77; }
mkdir -p "$work"
if [ ! -d "$work/node_modules/@foxglove/omgidl-serialization" ]; then
  (cd "$work" && [ -f package.json ] || echo '{"name":"pomnet-mcap-check","private":true,"type":"module"}' > package.json)
  if ! (cd "$work" && timeout 300 npm install --no-audit --no-fund @mcap/core @mcap/nodejs @mcap/support \
        @foxglove/omgidl-parser @foxglove/omgidl-serialization); then
    echo "SKIP: npm could not install the @mcap / @foxglove packages (no registry access?)"
    exit 77
  fi
fi
"$test_exe" --gtest_filter=RecordDds.PublishedSamplesComeBackFromTheFile || { echo "FAIL: recording step"; exit 1; }
file=$(dirname "$test_exe")/roundtrip.mcap
cp "$src/mcap_node_reader.mjs" "$work/"
node "$work/mcap_node_reader.mjs" "$file"
