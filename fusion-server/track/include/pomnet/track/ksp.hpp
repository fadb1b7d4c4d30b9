#pragma once
// Offline trajectories of several people from a sequence of occupancy maps:
// the k-shortest node-disjoint paths of Berclaz, Fleuret, Türetken & Fua,
// "Multiple Object Tracking Using K-Shortest Paths Optimization", IEEE TPAMI
// 33(9), 2011. For files (a whole run, or a window of one); the online
// tracker is tracker.hpp.
//
// Graph (time-expanded, a DAG): every kept cell-frame (t, k) is a node split
// into in -> out, capacity 1 (so paths are node-disjoint: one person per cell
// and frame), cost -log(rho / (1 - rho)) with rho = p clamped to
// [probability_clamp, 1 - probability_clamp]: negative where p > 0.5.
// out(t, k) -> in(t + 1, k') for every k' = k + offset of the neighbourhood
// (the cells a person reaches in one frame), cost 0. A source feeds in(0, k)
// and a sink drains out(T - 1, k) for every k; in between, trajectories enter
// and leave where `boundary` says: at the grid's border cells (default, the
// paper's entry/exit nodes: people come and go through the room's edges) or
// at any cell. Every source edge costs entry_cost (0 by default; with
// KspBoundary::anywhere a positive one keeps a trajectory from breaking at a
// frame where POM missed its person).
//
// Solution: successive shortest paths (the paper's section 4.3): the first
// by dynamic programming in the DAG's order, each later one by Dijkstra on
// the residual graph with reduced costs (potentials: Suurballe's method),
// stopping at the sink; paths are added while the total cost decreases (at
// most max_paths). The flow is then split into its trajectories.
//
// Memory, bounded: only the cell-frames whose probability, or that of a
// neighbourhood cell within keep_frames frames, reaches min_probability are
// nodes (the empty floor is left out); at most max_nodes of them, else an
// error naming the count. About 48 (|N| + 4) bytes per kept cell-frame
// (0.6 kB with a 3x3 neighbourhood) plus 4 bytes per input cell-frame; the
// default max_nodes is ~300 MB. Longer runs: split them into windows.

#include <cstdint>
#include <span>
#include <vector>

#include "pomnet/status.hpp"

namespace pomnet::track {

struct Point2 {
  double x = 0;
  double y = 0;
};

// A move of one frame: (dx, dy) in cells.
struct CellOffset {
  int dx = 0;
  int dy = 0;
};
// The (2r + 1)^2 offsets with |dx|, |dy| <= r, (0, 0) included.
std::vector<CellOffset> square_neighbourhood(int radius_cells);

struct OccupancyMaps {
  int cells_x = 0;
  int cells_y = 0;
  // frames * cells_x * cells_y probabilities in [0, 1], frame after frame;
  // cell k = iy * cells_x + ix (geometry::Grid's order).
  std::vector<double> probability;
  // cells_x * cells_y cell centres (m); may be empty (no positions out).
  std::vector<Point2> centres;
  int frames() const;
};

enum class KspBoundary {
  border,    // trajectories start and end at border cells (and at the first and last frame)
  anywhere,  // at any cell
};

struct KspParams {
  KspBoundary boundary = KspBoundary::border;
  double entry_cost = 0.0;          // added once per trajectory
  double probability_clamp = 1e-6;  // rho in [clamp, 1 - clamp]
  double min_probability = 1e-3;    // pruning threshold (see above)
  int keep_frames = 2;              // pruning: +- frames of the dilation
  int max_paths = 100;
  std::size_t max_nodes = 500'000;  // kept cell-frames
};

struct KspTrajectory {
  int first_frame = 0;            // index into the input frames
  std::vector<int> cells;         // one cell per frame from first_frame on
  std::vector<Point2> positions;  // their centres, when the maps have centres
  double cost = 0;                // its nodes' costs plus entry_cost
};

struct KspResult {
  std::vector<KspTrajectory> trajectories;  // by first frame, then first cell
  double total_cost = 0;
  std::size_t nodes = 0;  // kept cell-frames
  std::size_t edges = 0;  // graph edges, residual twins not counted
};

// Errors: sizes that do not match, a probability outside [0, 1] or NaN, an
// empty neighbourhood, bad parameters, more than max_nodes kept nodes.
Result<KspResult> k_shortest_paths(const OccupancyMaps& maps,
                                   std::span<const CellOffset> neighbourhood,
                                   const KspParams& params = {});

}  // namespace pomnet::track
