#!/usr/bin/env bash
# The seed's experiment, simulated and scored: `pomnet sim` on the paper
# scenario, `pomnet pom` on the ideal silhouette masks (through a .pom file
# that `pomnet import` writes from the room), and `pomnet eval` of the UWB log
# and the POM detections against the ground truth: a table like the seed's
# Tables II and III, table.csv and cdf.svg (like its Fig. 2).
#
# usage: tools/eval/scripts/paper_demo.sh BUILD_DIR OUT_DIR [SECONDS]
#   BUILD_DIR  a build tree with the pomnet executable (tools/pomnet)
#   OUT_DIR    where to write everything (created)
#   SECONDS    scenario seconds to simulate (default 60; the full run is 360)
set -euo pipefail
build=$(cd "${1:?usage: paper_demo.sh BUILD_DIR OUT_DIR [SECONDS]}" && pwd)
out=${2:?usage: paper_demo.sh BUILD_DIR OUT_DIR [SECONDS]}
mkdir -p "$out"
out=$(cd "$out" && pwd)
seconds=${3:-60}
here=$(cd "$(dirname "$0")" && pwd)
src=$(cd "$here/../../.." && pwd)
pomnet="$build/tools/pomnet"
room="$src/deploy/rooms/paper-room.textproto"

mkdir -p "$out"
"$pomnet" sim "$src/deploy/scenarios/paper.textproto" --out "$out/sim" --duration "$seconds" --no-video --quiet

frames=$(( $(wc -l < "$out/sim/frames.csv") - 1 ))
mkdir -p "$out/pom"
"$pomnet" import --room "$room" --write-pom "$out/pom/paper.pom" \
  --input-view-format 'view-f%f-c%c.png' --result-format 'proba-f%f.dat' --process 0 "$frames"
# The .pom names views view-f<frame>-c<camera>.png: link them to the masks.
# (camera index = sorted camera id, which is the room order for paper-room)
python3 - "$out" "$frames" <<'PY'
import os, sys
out, frames = sys.argv[1], int(sys.argv[2])
for c, cam in enumerate(sorted(os.listdir(os.path.join(out, "sim", "masks")))):
    for f in range(frames):
        link = os.path.join(out, "pom", "view-f%d-c%d.png" % (f, c))
        if os.path.lexists(link):
            os.remove(link)
        os.symlink("../sim/masks/%s/%06d.png" % (cam, f), link)
PY
( cd "$out/pom" && time "$pomnet" pom paper.pom --quiet --threads 2 )
python3 "$here/proba_to_detections.py" --results "$out/pom" --frames "$out/sim/frames.csv" \
  --cells-x 36 --cell 0.2 --out "$out/pom-detections.csv"

"$pomnet" eval --truth "$out/sim/truth.csv" \
  --estimates "$out/sim/uwb.csv" --kind uwb --label "UWB (simulated)" \
  --estimates "$out/pom-detections.csv" --label "POM, ideal masks" \
  --out-csv "$out/table.csv" --cdf "$out/cdf.svg" | tee "$out/table.txt"
