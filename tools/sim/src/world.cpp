#include "pomnet/sim/world.hpp"

#include <algorithm>
#include <cmath>

namespace pomnet::sim {
namespace {

double path_length(const Walker& w) {
  double len = 0;
  for (std::size_t i = 1; i < w.path.size(); ++i) len += (w.path[i] - w.path[i - 1]).norm();
  if (w.closed && w.path.size() > 1) len += (w.path.front() - w.path.back()).norm();
  return len;
}

// The point at arc length s in [0, len] and the segment's direction.
void point_at(const Walker& w, double s, Eigen::Vector2d& pos, Eigen::Vector2d& dir) {
  const std::size_t n = w.path.size();
  const std::size_t segments = w.closed ? n : n - 1;
  for (std::size_t i = 0; i < segments; ++i) {
    const Eigen::Vector2d a = w.path[i];
    const Eigen::Vector2d b = w.path[(i + 1) % n];
    const double l = (b - a).norm();
    if (l <= 0) continue;
    if (s <= l || i + 1 == segments) {
      const double u = std::clamp(s / l, 0.0, 1.0);
      pos = a + u * (b - a);
      dir = (b - a) / l;
      return;
    }
    s -= l;
  }
  pos = w.path.front();
  dir = {1, 0};
}

}  // namespace

WalkerState walker_state(const Walker& w, double t) {
  WalkerState st;
  const double len = path_length(w);
  if (w.path.size() < 2 || len <= 0) {
    st.pos = w.path.front();
    return st;
  }
  st.moving = true;
  st.distance = w.speed * t;
  double s = w.start_offset + st.distance;
  Eigen::Vector2d dir;
  if (w.closed) {
    s = std::fmod(s, len);
    if (s < 0) s += len;
    point_at(w, s, st.pos, dir);
  } else {
    s = std::fmod(s, 2 * len);
    if (s < 0) s += 2 * len;
    if (s <= len) {
      point_at(w, s, st.pos, dir);
    } else {
      point_at(w, 2 * len - s, st.pos, dir);
      dir = -dir;
    }
  }
  st.heading = std::atan2(dir.y(), dir.x());
  return st;
}

std::vector<BodyPart> body_parts(const Walker& w, const WalkerState& st) {
  const double H = w.height;
  const Eigen::Vector3d f(std::cos(st.heading), std::sin(st.heading), 0);  // forward
  const Eigen::Vector3d l(-f.y(), f.x(), 0);                                // left
  const Eigen::Vector3d up(0, 0, 1);
  const Eigen::Vector3d base(st.pos.x(), st.pos.y(), 0);
  const double leg = 0.48 * H;
  const double cycle = st.moving ? 2.0 * M_PI * st.distance / (2.0 * w.step_length) : 0.0;
  const double swing = st.moving ? 0.45 * std::sin(cycle) : 0.0;  // radians, left leg forward > 0
  const double drop = leg * (1.0 - std::cos(swing));
  std::vector<BodyPart> parts;
  auto finish = [&](BodyPart p) {
    Eigen::Vector3d c = Eigen::Vector3d::Zero();
    for (const auto& q : p.points) c += q;
    p.centre = c / static_cast<double>(p.points.size());
    parts.push_back(std::move(p));
  };
  // A limb: a box of (lateral x sagittal) thickness from `top` along the
  // direction at angle `a` from straight down, forward positive.
  auto limb = [&](const Eigen::Vector3d& top, double length, double a, double lat, double sag,
                  const cv::Vec3b& bgr) {
    const Eigen::Vector3d d = std::sin(a) * f - std::cos(a) * up;
    const Eigen::Vector3d n = std::cos(a) * f + std::sin(a) * up;
    BodyPart p;
    p.bgr = bgr;
    for (const Eigen::Vector3d& e : {top, Eigen::Vector3d(top + length * d)}) {
      for (double sl : {-0.5, 0.5}) {
        for (double sn : {-0.5, 0.5}) p.points.push_back(e + sl * lat * l + sn * sag * n);
      }
    }
    finish(std::move(p));
  };
  const double hip_z = leg - drop;
  for (int side : {1, -1}) {
    const double a = side * swing;
    limb(base + side * 0.09 * l + hip_z * up, leg, a, 0.15, 0.16, w.trousers_bgr);
  }
  // Torso: hips 0.34 wide, shoulders shoulder_width, 0.24 deep.
  {
    BodyPart p;
    p.bgr = w.shirt_bgr;
    const double z0 = hip_z - 0.04, z1 = 0.82 * H - drop;
    for (double sl : {-1.0, 1.0}) {
      for (double sf : {-1.0, 1.0}) {
        p.points.push_back(base + sl * 0.17 * l + sf * 0.11 * f + z0 * up);
        p.points.push_back(base + sl * 0.5 * (w.shoulder_width - 0.1) * l + sf * 0.12 * f + z1 * up);
      }
    }
    finish(std::move(p));
  }
  // Arms, swinging opposite to the legs.
  for (int side : {1, -1}) {
    const double a = -side * 0.7 * swing;
    const Eigen::Vector3d shoulder = base + side * 0.5 * (w.shoulder_width - 0.09) * l + (0.81 * H - drop) * up;
    limb(shoulder, 0.36 * H, a, 0.09, 0.10, w.shirt_bgr);
  }
  // Neck and head: an octagonal prism, 0.19 wide, top at H.
  {
    BodyPart p;
    p.bgr = w.skin_bgr;
    const double z0 = 0.86 * H - drop, z1 = H - drop;
    for (int k = 0; k < 8; ++k) {
      const double ang = k * M_PI / 4;
      const Eigen::Vector3d r = 0.095 * (std::cos(ang) * f + std::sin(ang) * l);
      p.points.push_back(base + r + z0 * up);
      p.points.push_back(base + r + z1 * up);
    }
    finish(std::move(p));
  }
  return parts;
}

}  // namespace pomnet::sim
