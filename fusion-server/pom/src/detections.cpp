#include "pomnet/pom/detections.hpp"

#include <cmath>
#include <string>

namespace pomnet::pom {

Result<std::vector<Detection>> extract_detections(std::span<const double> probability, int cells_x,
                                                  int cells_y, std::span<const Point2> centres,
                                                  const DetectionParams& params) {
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

}  // namespace pomnet::pom
