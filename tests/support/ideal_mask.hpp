#pragma once
// For tests: the silhouette the POM model assumes, i.e. the union of the POM
// rectangles of people standing at `people` in camera `camera`'s view
// (values 0/1), and the same RLE coded as an edge camera would publish it.

#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "pomnet/config/room.hpp"
#include "pomnet/geometry.hpp"
#include "pomnet/rle.hpp"

namespace pomnet::testing {

inline std::vector<std::uint8_t> ideal_mask(const config::Room& room, int camera,
                                            const std::vector<Eigen::Vector2d>& people) {
  const auto cam = geometry::CameraModel::from_config(room.cameras(camera));
  const int w = cam->view_width();
  const int h = cam->view_height();
  std::vector<std::uint8_t> mask(static_cast<std::size_t>(w) * h, 0);
  for (const auto& p : people) {
    const PomRect r = geometry::person_rectangle(*cam, p);
    if (!r.visible()) continue;
    for (int y = r.ymin; y <= r.ymax; ++y)
      for (int x = r.xmin; x <= r.xmax; ++x) mask[static_cast<std::size_t>(y) * w + x] = 1;
  }
  return mask;
}

inline std::vector<std::uint8_t> ideal_mask_rle(const config::Room& room, int camera,
                                                const std::vector<Eigen::Vector2d>& people) {
  const auto mask = ideal_mask(room, camera, people);
  const int w = static_cast<int>(room.cameras(camera).view_width());
  const int h = static_cast<int>(room.cameras(camera).view_height());
  return rle::encode_mask(mask.data(), w, h, w);
}

}  // namespace pomnet::testing
