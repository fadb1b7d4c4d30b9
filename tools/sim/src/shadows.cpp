#include "pomnet/sim/shadows.hpp"

#include <algorithm>
#include <cmath>

namespace pomnet::sim {
namespace {

constexpr double kNear = 0.05;   // m: nearest camera depth kept
constexpr double kMargin = 1.1;  // the clipping frustum, relative to the field of view
constexpr double kPiece = 0.10;  // m: longest straight piece before distortion
constexpr int kMaxPieces = 24;

// Convex hull (Andrew's monotone chain), counter-clockwise.
std::vector<Eigen::Vector2d> hull_of(std::vector<Eigen::Vector2d> p) {
  std::sort(p.begin(), p.end(), [](const auto& a, const auto& b) {
    return a.x() < b.x() || (a.x() == b.x() && a.y() < b.y());
  });
  if (p.size() < 3) return p;
  auto cross = [](const Eigen::Vector2d& o, const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
    return (a.x() - o.x()) * (b.y() - o.y()) - (a.y() - o.y()) * (b.x() - o.x());
  };
  std::vector<Eigen::Vector2d> h(2 * p.size());
  std::size_t k = 0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    while (k >= 2 && cross(h[k - 2], h[k - 1], p[i]) <= 0) --k;
    h[k++] = p[i];
  }
  for (std::size_t i = p.size() - 1, t = k + 1; i-- > 0;) {
    while (k >= t && cross(h[k - 2], h[k - 1], p[i]) <= 0) --k;
    h[k++] = p[i];
  }
  h.resize(k - 1);
  return h;
}

// Sutherland-Hodgman: the part of a convex polygon where n . p + d >= 0.
void clip(std::vector<Eigen::Vector3d>& poly, const Eigen::Vector3d& n, double d) {
  if (poly.empty()) return;
  std::vector<Eigen::Vector3d> out;
  out.reserve(poly.size() + 2);
  for (std::size_t i = 0; i < poly.size(); ++i) {
    const Eigen::Vector3d& a = poly[i];
    const Eigen::Vector3d& b = poly[(i + 1) % poly.size()];
    const double fa = n.dot(a) + d, fb = n.dot(b) + d;
    if (fa >= 0) out.push_back(a);
    if ((fa >= 0) != (fb >= 0)) out.push_back(a + (fa / (fa - fb)) * (b - a));
  }
  poly = std::move(out);
}

}  // namespace

ShadowProjector::ShadowProjector(const geometry::CameraModel& camera, RoomBox room, double max_x,
                                 double max_y)
    : camera_(camera), room_(room) {
  // Camera-frame half-spaces n_c . X_c + d_c >= 0, moved to the room frame:
  // X_c = R X + t gives (R^T n_c) . X + (n_c . t + d_c) >= 0.
  const double mx = kMargin * max_x, my = kMargin * max_y;
  const Eigen::Vector3d cam_planes[5] = {
      {0, 0, 1}, {-1, 0, mx}, {1, 0, mx}, {0, -1, my}, {0, 1, my}};
  const double cam_d[5] = {-kNear, 0, 0, 0, 0};
  for (int i = 0; i < 5; ++i) {
    frustum_.push_back(
        Plane{camera_.R().transpose() * cam_planes[i], cam_planes[i].dot(camera_.t()) + cam_d[i]});
  }
}

void ShadowProjector::outlines(const BodyPart& part, const Eigen::Vector3d& L, bool walls,
                               std::vector<std::vector<cv::Point2d>>& out) const {
  struct Surface {
    int axis;  // the plane is p[axis] = value
    double value;
  };
  const Surface floor{2, 0.0};
  const Surface all[5] = {floor, {0, room_.x0}, {0, room_.x1}, {1, room_.y0}, {1, room_.y1}};
  const double lo[3] = {room_.x0, room_.y0, 0.0};
  const double hi[3] = {room_.x1, room_.y1, room_.z1};
  std::vector<Eigen::Vector2d> flat;
  std::vector<Eigen::Vector3d> poly;
  for (int si = 0; si < (walls ? 5 : 1); ++si) {
    const Surface& s = all[si];
    const int a = s.axis, b = (a + 1) % 3, c = (a + 2) % 3;
    const double num = s.value - L[a];
    if (std::abs(num) < 1e-9) continue;
    flat.clear();
    bool ok = true;
    for (const auto& q : part.points) {
      const double den = q[a] - L[a];
      // The point must lie between the light and the surface (or on it).
      if (den * num <= 0 || std::abs(den) < 1e-6 || num / den < 1.0 - 1e-9 || num / den > 1e3) {
        ok = false;
        break;
      }
      const Eigen::Vector3d p = L + (num / den) * (q - L);
      flat.emplace_back(p[b], p[c]);
    }
    if (!ok || flat.size() < 3) continue;
    const auto hull = hull_of(flat);
    if (hull.size() < 3) continue;
    poly.clear();
    for (const auto& h : hull) {
      Eigen::Vector3d p;
      p[a] = s.value;
      p[b] = h.x();
      p[c] = h.y();
      poly.push_back(p);
    }
    // The surface's rectangle, then what the camera can see.
    for (int k : {b, c}) {
      clip(poly, Eigen::Vector3d::Unit(k), -lo[k]);
      clip(poly, -Eigen::Vector3d::Unit(k), hi[k]);
    }
    for (const auto& pl : frustum_) clip(poly, pl.n, pl.d);
    if (poly.size() < 3) continue;
    std::vector<cv::Point2d> img;
    for (std::size_t i = 0; i < poly.size() && ok; ++i) {
      const Eigen::Vector3d& p0 = poly[i];
      const Eigen::Vector3d& p1 = poly[(i + 1) % poly.size()];
      const int pieces =
          std::clamp(static_cast<int>(std::ceil((p1 - p0).norm() / kPiece)), 1, kMaxPieces);
      for (int j = 0; j < pieces; ++j) {
        const auto px = camera_.project(p0 + (static_cast<double>(j) / pieces) * (p1 - p0));
        if (!px) {
          ok = false;
          break;
        }
        img.emplace_back(px->x(), px->y());
      }
    }
    if (ok && img.size() >= 3) out.push_back(std::move(img));
  }
}

}  // namespace pomnet::sim
