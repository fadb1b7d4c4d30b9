#include "pomnet/pom/detections.hpp"

#include <algorithm>
#include <cmath>
#include <string>

namespace pomnet::pom {
namespace {

Status check_map(std::span<const double> probability, int cells_x, int cells_y, std::span<const Point2> centres) {
  if (cells_x < 0 || cells_y < 0) return Status::error("detections: negative grid size");
  const std::size_t n = static_cast<std::size_t>(cells_x) * static_cast<std::size_t>(cells_y);
  if (probability.size() != n || centres.size() != n) {
    return Status::error("detections: " + std::to_string(probability.size()) + " probabilities and " +
                         std::to_string(centres.size()) + " centres for a " + std::to_string(cells_x) + "x" +
                         std::to_string(cells_y) + " grid");
  }
  for (std::size_t k = 0; k < n; ++k) {
    if (!(probability[k] >= 0 && probability[k] <= 1)) {
      return Status::error("detections: probability of cell " + std::to_string(k) + " is not in [0, 1]");
    }
  }
  return Status::ok_status();
}

}  // namespace

Result<std::vector<Detection>> extract_detections(std::span<const double> probability, int cells_x,
                                                  int cells_y, std::span<const Point2> centres,
                                                  const DetectionParams& params) {
  if (Status s = check_map(probability, cells_x, cells_y, centres); !s) return s;
  const std::size_t n = static_cast<std::size_t>(cells_x) * static_cast<std::size_t>(cells_y);
  std::vector<Detection> out;
  std::vector<int> label(n, -1);
  std::vector<int> stack;
  for (std::size_t start = 0; start < n; ++start) {
    if (label[start] >= 0 || !(probability[start] > params.threshold)) continue;
    const int id = static_cast<int>(out.size());
    Detection d;
    double wx = 0, wy = 0, ux = 0, uy = 0;
    label[start] = id;
    stack.assign(1, static_cast<int>(start));
    while (!stack.empty()) {
      const int k = stack.back();
      stack.pop_back();
      const double p = probability[static_cast<std::size_t>(k)];
      d.total_probability += p;
      ++d.nb_cells;
      wx += p * centres[static_cast<std::size_t>(k)].x;
      wy += p * centres[static_cast<std::size_t>(k)].y;
      ux += centres[static_cast<std::size_t>(k)].x;
      uy += centres[static_cast<std::size_t>(k)].y;
      if (p > d.peak_probability || (p == d.peak_probability && k < d.peak_cell)) {
        d.peak_probability = p;
        d.peak_cell = k;
      }
      const int ix = k % cells_x;
      const int iy = k / cells_x;
      for (int dy = -1; dy <= 1; ++dy) {
        for (int dx = -1; dx <= 1; ++dx) {
          if ((dx == 0 && dy == 0) || (!params.eight_connected && dx != 0 && dy != 0)) continue;
          const int jx = ix + dx;
          const int jy = iy + dy;
          if (jx < 0 || jy < 0 || jx >= cells_x || jy >= cells_y) continue;
          const auto j = static_cast<std::size_t>(jy) * static_cast<std::size_t>(cells_x) + static_cast<std::size_t>(jx);
          if (label[j] >= 0 || !(probability[j] > params.threshold)) continue;
          label[j] = id;
          stack.push_back(static_cast<int>(j));
        }
      }
    }
    // (A negative threshold can admit cells of probability 0: plain mean then.)
    d.position = d.total_probability > 0 ? Point2{wx / d.total_probability, wy / d.total_probability}
                                         : Point2{ux / d.nb_cells, uy / d.nb_cells};
    out.push_back(d);
  }
  return out;
}

Result<std::vector<Detection>> extract_mass_peaks(std::span<const double> probability, int cells_x, int cells_y,
                                                  std::span<const Point2> centres, const MassPeakParams& params) {
  if (Status s = check_map(probability, cells_x, cells_y, centres); !s) return s;
  if (!(params.radius > 0 && std::isfinite(params.radius)))
    return Status::error("detections: the mass radius must be > 0, got " + std::to_string(params.radius));
  if (!(params.min_mass > 0 && std::isfinite(params.min_mass)))
    return Status::error("detections: the least mass must be > 0, got " + std::to_string(params.min_mass));
  std::vector<Detection> out;
  if (cells_x == 0 || cells_y == 0) return out;
  // The grid from its centres: pitch and first centre; the cells within the
  // radius of a point lie within `reach` cells of its nearest cell.
  double pitch = 0;
  if (cells_x > 1) pitch = std::abs(centres[1].x - centres[0].x);
  if (cells_y > 1) pitch = std::max(pitch, std::abs(centres[static_cast<std::size_t>(cells_x)].y - centres[0].y));
  if (!(pitch > 0)) pitch = 2 * params.radius;  // one cell: it is its own neighbourhood
  const int reach = static_cast<int>(std::ceil(params.radius / pitch));
  const double r2 = params.radius * params.radius * (1 + 1e-9);
  std::vector<double> p(probability.begin(), probability.end());
  // Calls f(j) for every cell j whose centre lies within the radius of (x, y).
  auto near = [&](double x, double y, auto&& f) {
    const int ix = static_cast<int>(std::lround((x - centres[0].x) / pitch));
    const int iy = static_cast<int>(std::lround((y - centres[0].y) / pitch));
    for (int jy = std::max(0, iy - reach); jy <= std::min(cells_y - 1, iy + reach); ++jy) {
      for (int jx = std::max(0, ix - reach); jx <= std::min(cells_x - 1, ix + reach); ++jx) {
        const std::size_t j = static_cast<std::size_t>(jy) * static_cast<std::size_t>(cells_x) + static_cast<std::size_t>(jx);
        const double dx = centres[j].x - x, dy = centres[j].y - y;
        if (dx * dx + dy * dy <= r2) f(j);
      }
    }
  };
  // At most this many cells lie in a disc: a seed below min_mass / it cannot
  // gather min_mass from cells no more probable than itself.
  int disc_cells = 0;
  near(centres[0].x + reach * pitch, centres[0].y + reach * pitch, [&](std::size_t) { ++disc_cells; });
  const double least_seed = params.min_mass / std::max(disc_cells, 1);
  // Seeds in decreasing probability (lowest index first on ties).
  std::vector<int> order(p.size());
  for (std::size_t k = 0; k < p.size(); ++k) order[k] = static_cast<int>(k);
  std::stable_sort(order.begin(), order.end(), [&](int a, int b) { return p[static_cast<std::size_t>(a)] > p[static_cast<std::size_t>(b)]; });
  std::vector<std::size_t> disc;
  for (int seed : order) {
    const auto sk = static_cast<std::size_t>(seed);
    if (probability[sk] < least_seed) break;
    if (!(p[sk] > 0)) continue;  // used up by an earlier person
    // Mean shift from the seed: the disc's probability-weighted centre, until
    // it stops moving (a plateau's centre, not its first cell).
    double cx = centres[sk].x, cy = centres[sk].y, mass = 0;
    for (int step = 0; step < 20; ++step) {
      double m = 0, wx = 0, wy = 0;
      near(cx, cy, [&](std::size_t j) {
        m += p[j];
        wx += p[j] * centres[j].x;
        wy += p[j] * centres[j].y;
      });
      mass = m;
      if (!(m > 0)) break;
      const double nx = wx / m, ny = wy / m;
      const bool settled = std::hypot(nx - cx, ny - cy) < 1e-3 * pitch;
      cx = nx;
      cy = ny;
      if (settled) break;
    }
    if (!(mass > params.min_mass)) continue;
    disc.clear();
    near(cx, cy, [&](std::size_t j) {
      if (p[j] > 0) disc.push_back(j);
    });
    Detection d;
    double wx = 0, wy = 0;
    for (std::size_t j : disc) {
      d.total_probability += p[j];
      wx += p[j] * centres[j].x;
      wy += p[j] * centres[j].y;
    }
    if (!(d.total_probability > params.min_mass)) continue;
    for (std::size_t j : disc) {
      ++d.nb_cells;
      const int jc = static_cast<int>(j);
      if (p[j] > d.peak_probability || (p[j] == d.peak_probability && jc < d.peak_cell)) {
        d.peak_probability = p[j];
        d.peak_cell = jc;
      }
      p[j] = 0;  // used up
    }
    d.position = Point2{wx / d.total_probability, wy / d.total_probability};
    out.push_back(d);
  }
  return out;
}

}  // namespace pomnet::pom
