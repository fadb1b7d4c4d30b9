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
build=${1:?usage: paper_demo.sh BUILD_DIR OUT_DIR [SECONDS]}
out=${2:?usage: paper_demo.sh BUILD_DIR OUT_DIR [SECONDS]}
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
cams=$(ls "$out/sim/masks")
c=0
for cam in $cams; do
  for ((f = 0; f < frames; f++)); do
    ln -sf "../sim/masks/$cam/$(printf %06d "$f").png" "$out/pom/view-f$f-c$c.png"
  done
  c=$((c + 1))
done
( cd "$out/pom" && time "$pomnet" pom paper.pom --quiet --threads 2 )
python3 "$here/proba_to_detections.py" --results "$out/pom" --frames "$out/sim/frames.csv" \
  --cells-x 36 --cell 0.2 --out "$out/pom-detections.csv"

"$pomnet" eval --truth "$out/sim/truth.csv" \
  --estimates "$out/sim/uwb.csv" --kind uwb --label "UWB (simulated)" \
  --estimates "$out/pom-detections.csv" --label "POM, ideal masks" \
  --out-csv "$out/table.csv" --cdf "$out/cdf.svg" | tee "$out/table.txt"
