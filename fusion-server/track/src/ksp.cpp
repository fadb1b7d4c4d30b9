#include "pomnet/track/ksp.hpp"

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <queue>
#include <string>

namespace pomnet::track {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr int kSource = 0;
constexpr int kSink = 1;
int in_node(int i) { return 2 + 2 * i; }
int out_node(int i) { return 3 + 2 * i; }

// The residual graph: forward star, edge e's twin is e ^ 1 (forward edges even).
class Graph {
 public:
  explicit Graph(int nodes) : head_(static_cast<std::size_t>(nodes), -1) {}
  void reserve(std::size_t edges) { edges_.reserve(2 * edges); }
  void add(int from, int to, double cost) {
    edges_.push_back(Edge{to, head_[from], cost, 1});
    head_[from] = static_cast<int>(edges_.size()) - 1;
    edges_.push_back(Edge{from, head_[to], -cost, 0});
    head_[to] = static_cast<int>(edges_.size()) - 1;
  }
  struct Edge {
    int to;
    int next;
    double cost;
    int cap;
  };
  int head(int u) const { return head_[u]; }
  Edge& edge(int e) { return edges_[e]; }
  const Edge& edge(int e) const { return edges_[e]; }
  int nodes() const { return static_cast<int>(head_.size()); }
  std::size_t edges() const { return edges_.size() / 2; }

 private:
  std::vector<int> head_;
  std::vector<Edge> edges_;
};

// Shortest distances from the source in topological order (source, then the
// kept cell-frames in order, in before out; the sink has no out-edges).
std::vector<double> dag_distances(const Graph& g) {
  std::vector<double> d(g.nodes(), kInf);
  if (d.empty()) return d;
  d[kSource] = 0;
  auto relax = [&](int u) {
    if (d[u] == kInf) return;
    for (int e = g.head(u); e >= 0; e = g.edge(e).next) {
      const auto& ed = g.edge(e);
      if (ed.cap > 0 && d[u] + ed.cost < d[ed.to]) d[ed.to] = d[u] + ed.cost;
    }
  };
  relax(kSource);
  for (int u = 2; u < g.nodes(); ++u) relax(u);
  return d;
}

// Dijkstra with reduced costs from the source until the sink is settled.
// Fills dist (capped) and prev_edge; returns the sink's reduced distance or
// infinity when it cannot be reached.
double dijkstra(const Graph& g, const std::vector<double>& pot, std::vector<double>& dist,
                std::vector<int>& prev_edge) {
  std::fill(dist.begin(), dist.end(), kInf);
  std::fill(prev_edge.begin(), prev_edge.end(), -1);
  using Item = std::pair<double, int>;
  std::priority_queue<Item, std::vector<Item>, std::greater<>> heap;
  dist[kSource] = 0;
  heap.push({0.0, kSource});
  while (!heap.empty()) {
    const auto [du, u] = heap.top();
    heap.pop();
    if (du > dist[u]) continue;
    if (u == kSink) break;
    for (int e = g.head(u); e >= 0; e = g.edge(e).next) {
      const auto& ed = g.edge(e);
      if (ed.cap <= 0 || pot[ed.to] == kInf) continue;
      const double rc = std::max(0.0, ed.cost + pot[u] - pot[ed.to]);
      if (du + rc < dist[ed.to]) {
        dist[ed.to] = du + rc;
        prev_edge[ed.to] = e;
        heap.push({dist[ed.to], ed.to});
      }
    }
  }
  return dist[kSink];
}

}  // namespace

std::vector<CellOffset> square_neighbourhood(int radius_cells) {
  std::vector<CellOffset> out;
  for (int dy = -radius_cells; dy <= radius_cells; ++dy) {
    for (int dx = -radius_cells; dx <= radius_cells; ++dx) out.push_back({dx, dy});
  }
  return out;
}

int OccupancyMaps::frames() const {
  const std::size_t cells = static_cast<std::size_t>(std::max(cells_x, 0)) * std::max(cells_y, 0);
  return cells == 0 ? 0 : static_cast<int>(probability.size() / cells);
}

Result<KspResult> k_shortest_paths(const OccupancyMaps& maps,
                                   std::span<const CellOffset> neighbourhood,
                                   const KspParams& params) {
  const int cx = maps.cells_x, cy = maps.cells_y;
  if (cx <= 0 || cy <= 0) return Status::error("ksp: the grid has no cells");
  const std::size_t cells = static_cast<std::size_t>(cx) * cy;
  if (maps.probability.size() % cells != 0) {
    return Status::error("ksp: " + std::to_string(maps.probability.size()) +
                         " probabilities are not whole frames of " + std::to_string(cells) +
                         " cells");
  }
  if (!maps.centres.empty() && maps.centres.size() != cells) {
    return Status::error("ksp: " + std::to_string(maps.centres.size()) + " centres for " +
                         std::to_string(cells) + " cells");
  }
  if (neighbourhood.empty()) return Status::error("ksp: empty neighbourhood");
  if (!(params.probability_clamp > 0 && params.probability_clamp < 0.5) ||
      !(params.min_probability >= 0) || params.keep_frames < 0 || params.max_paths < 0 ||
      !std::isfinite(params.entry_cost)) {
    return Status::error("ksp: bad parameters");
  }
  for (std::size_t k = 0; k < maps.probability.size(); ++k) {
    const double p = maps.probability[k];
    if (!(p >= 0 && p <= 1)) {
      return Status::error("ksp: probability " + std::to_string(p) + " at frame " +
                           std::to_string(k / cells) + ", cell " + std::to_string(k % cells) +
                           " is outside [0, 1]");
    }
  }
  const int frames = maps.frames();
  KspResult result;
  if (frames == 0) return result;

  // Pruning: the neighbourhood's maximum, then the maximum over +- keep_frames.
  const auto& prob = maps.probability;
  std::vector<double> spatial(prob.size(), 0.0);
  for (int t = 0; t < frames; ++t) {
    const double* p = &prob[static_cast<std::size_t>(t) * cells];
    double* s = &spatial[static_cast<std::size_t>(t) * cells];
    for (int iy = 0; iy < cy; ++iy) {
      for (int ix = 0; ix < cx; ++ix) {
        double m = 0;
        for (const auto& o : neighbourhood) {
          const int jx = ix + o.dx, jy = iy + o.dy;
          if (jx >= 0 && jx < cx && jy >= 0 && jy < cy) m = std::max(m, p[jy * cx + jx]);
        }
        s[iy * cx + ix] = m;
      }
    }
  }
  std::vector<int> index(prob.size(), -1);
  std::size_t kept_count = 0;
  for (int t = 0; t < frames; ++t) {
    const int t0 = std::max(0, t - params.keep_frames);
    const int t1 = std::min(frames - 1, t + params.keep_frames);
    for (std::size_t k = 0; k < cells; ++k) {
      bool keep = false;
      for (int u = t0; u <= t1 && !keep; ++u) {
        keep = spatial[static_cast<std::size_t>(u) * cells + k] >= params.min_probability;
      }
      if (keep) index[static_cast<std::size_t>(t) * cells + k] = static_cast<int>(kept_count++);
    }
  }
  if (kept_count > params.max_nodes) {
    return Status::error(
        "ksp: " + std::to_string(kept_count) + " cell-frames to keep, more than max_nodes " +
        std::to_string(params.max_nodes) + " (use a shorter window or a higher min_probability)");
  }
  std::vector<int> frame_of, cell_of;
  frame_of.reserve(kept_count);
  cell_of.reserve(kept_count);
  for (std::size_t n = 0; n < prob.size(); ++n) {
    if (index[n] < 0) continue;
    frame_of.push_back(static_cast<int>(n / cells));
    cell_of.push_back(static_cast<int>(n % cells));
  }
  spatial = {};
  const int kept = static_cast<int>(frame_of.size());
  result.nodes = frame_of.size();

  // The graph.
  const double lo = params.probability_clamp, hi = 1.0 - params.probability_clamp;
  auto node_cost = [&](int i) {
    const double rho =
        std::clamp(prob[static_cast<std::size_t>(frame_of[i]) * cells + cell_of[i]], lo, hi);
    return -std::log(rho / (1.0 - rho));
  };
  auto is_boundary = [&](int k) {
    if (params.boundary == KspBoundary::anywhere) return true;
    const int ix = k % cx, iy = k / cx;
    return ix == 0 || iy == 0 || ix == cx - 1 || iy == cy - 1;
  };
  Graph g(2 + 2 * kept);
  g.reserve(static_cast<std::size_t>(kept) * (neighbourhood.size() + 3));
  for (int i = 0; i < kept; ++i) {
    const int t = frame_of[i], k = cell_of[i];
    const bool border = is_boundary(k);
    if (t == 0 || border) g.add(kSource, in_node(i), params.entry_cost);
    g.add(in_node(i), out_node(i), node_cost(i));
    if (t + 1 < frames) {
      const int ix = k % cx, iy = k / cx;
      for (const auto& o : neighbourhood) {
        const int jx = ix + o.dx, jy = iy + o.dy;
        if (jx < 0 || jx >= cx || jy < 0 || jy >= cy) continue;
        const int j = index[static_cast<std::size_t>(t + 1) * cells + jy * cx + jx];
        if (j >= 0) g.add(out_node(i), in_node(j), 0.0);
      }
    }
    if (t == frames - 1 || border) g.add(out_node(i), kSink, 0.0);
  }
  index = {};
  result.edges = g.edges();

  // Successive shortest paths.
  std::vector<double> pot = dag_distances(g);
  std::vector<double> dist(g.nodes());
  std::vector<int> prev_edge(g.nodes());
  for (int k = 0; k < params.max_paths && pot[kSink] < kInf; ++k) {
    const double d_sink = dijkstra(g, pot, dist, prev_edge);
    if (d_sink == kInf) break;
    const double path_cost = d_sink + pot[kSink] - pot[kSource];
    if (path_cost >= -1e-9) break;
    for (int v = kSink; v != kSource;) {
      const int e = prev_edge[v];
      g.edge(e).cap -= 1;
      g.edge(e ^ 1).cap += 1;
      v = g.edge(e ^ 1).to;
    }
    for (int v = 0; v < g.nodes(); ++v) {
      if (pot[v] < kInf) pot[v] += std::min(dist[v], d_sink);
    }
  }

  // Trajectories: follow the flow from every used source edge.
  auto used_forward = [&](int u) {
    for (int e = g.head(u); e >= 0; e = g.edge(e).next) {
      if ((e & 1) == 0 && g.edge(e).cap == 0) return g.edge(e).to;
    }
    return -1;
  };
  for (int e = g.head(kSource); e >= 0; e = g.edge(e).next) {
    if ((e & 1) != 0 || g.edge(e).cap != 0) continue;
    KspTrajectory tr;
    tr.cost = params.entry_cost;
    int v = g.edge(e).to;
    tr.first_frame = frame_of[(v - 2) / 2];
    while (v != kSink && v >= 2) {
      const int i = (v - 2) / 2;
      tr.cells.push_back(cell_of[i]);
      if (!maps.centres.empty()) tr.positions.push_back(maps.centres[cell_of[i]]);
      tr.cost += node_cost(i);
      v = used_forward(used_forward(in_node(i)));
    }
    result.total_cost += tr.cost;
    result.trajectories.push_back(std::move(tr));
  }
  std::sort(result.trajectories.begin(), result.trajectories.end(),
            [](const KspTrajectory& a, const KspTrajectory& b) {
              return a.first_frame != b.first_frame ? a.first_frame < b.first_frame
                                                    : a.cells.front() < b.cells.front();
            });
  return result;
}

}  // namespace pomnet::track
