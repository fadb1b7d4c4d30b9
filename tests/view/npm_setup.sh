#!/bin/sh
# Installs the npm packages of the view tests into DIR (once): the Foxglove
# WebSocket client (@foxglove/ws-protocol + ws), the schema decoders
# (protobufjs, @foxglove/omgidl-*), and puppeteer-core (drives Debian's
# chromium; downloads no browser). Exit 77 (skip) with a line saying why when
# node/npm are missing or the registry cannot be reached.
# usage: npm_setup.sh DIR
set -u
dir=$1
command -v node >/dev/null 2>&1 || { echo "SKIP: node not found (apt-get install nodejs npm)"; exit 77; }
command -v npm >/dev/null 2>&1 || { echo "SKIP: npm not found (apt-get install npm)"; exit 77; }
mkdir -p "$dir"
if [ -d "$dir/node_modules/puppeteer-core" ] && [ -d "$dir/node_modules/@foxglove/ws-protocol" ] &&
   [ -d "$dir/node_modules/@foxglove/omgidl-serialization" ] && [ -d "$dir/node_modules/protobufjs" ] &&
   [ -d "$dir/node_modules/ws" ]; then
  exit 0
fi
[ -f "$dir/package.json" ] || echo '{"name":"pomnet-view-check","private":true,"type":"module"}' > "$dir/package.json"
if ! (cd "$dir" && timeout 300 npm install --no-audit --no-fund @foxglove/ws-protocol ws protobufjs \
      @foxglove/omgidl-parser @foxglove/omgidl-serialization puppeteer-core); then
  echo "SKIP: npm could not install @foxglove/ws-protocol, ws, protobufjs, @foxglove/omgidl-*, puppeteer-core (no registry access?)"
  exit 77
fi
exit 0
