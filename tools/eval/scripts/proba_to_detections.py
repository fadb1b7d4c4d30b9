#!/usr/bin/env python3
"""Turns `pomnet pom` result files (proba-f<frame>.dat: one "location
probability" line per grid cell) into a detections CSV for `pomnet eval`
(frame,time_ns,x,y,p,tag): cells with P > threshold, 8-connected cells
merged into one person at their probability-weighted centre, p = the largest
P of the group. The grid is given on the command line (cells_x, cell size,
origin); frame times come from the simulator's frames.csv."""
import argparse
import os
import sys


def main():
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--results", required=True, help="folder with proba-f<frame>.dat")
    ap.add_argument("--frames", required=True, help="frames.csv (frame,time_ns)")
    ap.add_argument("--cells-x", type=int, required=True)
    ap.add_argument("--cell", type=float, required=True)
    ap.add_argument("--origin-x", type=float, default=0.0)
    ap.add_argument("--origin-y", type=float, default=0.0)
    ap.add_argument("--threshold", type=float, default=0.5)
    ap.add_argument("--out", required=True)
    a = ap.parse_args()
    times = {}
    with open(a.frames) as f:
        next(f)
        for line in f:
            fr, t = line.strip().split(",")
            times[int(fr)] = int(t)
    missing = 0
    with open(a.out, "w") as out:
        out.write("frame,time_ns,x,y,p,tag\n")
        for fr in sorted(times):
            path = os.path.join(a.results, "proba-f%d.dat" % fr)
            if not os.path.exists(path):
                missing += 1
                continue
            on = {}
            with open(path) as f:
                for line in f:
                    parts = line.split()
                    if len(parts) != 2:
                        continue
                    k, p = int(parts[0]), float(parts[1])
                    if p > a.threshold:
                        on[k] = p
            seen = set()
            for k in sorted(on):
                if k in seen:
                    continue
                stack, group = [k], []
                seen.add(k)
                while stack:
                    c = stack.pop()
                    group.append(c)
                    cx, cy = c % a.cells_x, c // a.cells_x
                    for dx in (-1, 0, 1):
                        for dy in (-1, 0, 1):
                            nx, ny = cx + dx, cy + dy
                            if nx < 0 or nx >= a.cells_x or ny < 0:
                                continue
                            n = ny * a.cells_x + nx
                            if n in on and n not in seen:
                                seen.add(n)
                                stack.append(n)
                w = sum(on[c] for c in group)
                x = sum(on[c] * (a.origin_x + (c % a.cells_x + 0.5) * a.cell) for c in group) / w
                y = sum(on[c] * (a.origin_y + (c // a.cells_x + 0.5) * a.cell) for c in group) / w
                out.write("%d,%d,%.4f,%.4f,%.4f,\n" % (fr, times[fr], x, y, max(on[c] for c in group)))
    if missing:
        print("proba_to_detections: %d frames had no result file" % missing, file=sys.stderr)


if __name__ == "__main__":
    main()
