#pragma once
// The benches' synthetic input: three people walking through the paper room
// (the seed's three lines), seen by one camera at its POM view size, with 1 %
// of the pixels flipped, RLE coded as an edge camera would send them.

#include <cmath>
#include <cstdint>
#include <random>
#include <stdexcept>
#include <vector>

#include <Eigen/Core>

#include "pomnet/config/room.hpp"
#include "pomnet/geometry.hpp"
#include "pomnet/rle.hpp"

namespace pomnet::bench {

// count frames at fps of camera index `camera`; the noise is the same on
// every run (seeded per camera).
inline std::vector<std::vector<std::uint8_t>> walking_frames(const config::Room& room, int camera, int count,
                                                             double fps) {
  std::mt19937 rng(7 + static_cast<unsigned>(camera));
  auto cam = geometry::CameraModel::from_config(room.cameras(camera));
  if (!cam) throw std::runtime_error(cam.error());
  const int w = cam->view_width(), h = cam->view_height();
  std::vector<std::vector<std::uint8_t>> out;
  for (int f = 0; f < count; ++f) {
    std::vector<std::uint8_t> mask(static_cast<std::size_t>(w) * h, 0);
    const double t = f / fps;
    const Eigen::Vector2d people[] = {{1.5 + 0.5 * std::sin(t), 1.5}, {3.5, 3.0 + 0.8 * std::cos(t)},
                                      {5.5 - 0.1 * t, 5.0}};
    for (const auto& p : people) {
      const PomRect r = geometry::person_rectangle(*cam, p);
      for (int y = r.ymin; r.visible() && y <= r.ymax; ++y)
        for (int x = r.xmin; x <= r.xmax; ++x) mask[static_cast<std::size_t>(y) * w + x] = 1;
    }
    std::uniform_int_distribution<std::size_t> pixel(0, mask.size() - 1);
    for (std::size_t n = 0; n < mask.size() / 100; ++n) mask[pixel(rng)] ^= 1;
    out.push_back(rle::encode_mask(mask.data(), w, h, w));
  }
  return out;
}

}  // namespace pomnet::bench
