#include "pomnet/sim/world.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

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

namespace {

constexpr double kGaitEase = 0.4;  // s: the stride fades out before a stop and back in after it

}  // namespace

WalkerState walker_state(const Walker& w, double t) {
  WalkerState st;
  const double len = path_length(w);
  if (w.path.size() < 2 || len <= 0) {
    st.pos = w.path.front();
    return st;
  }
  st.moving = true;
  // Metres walked: walking time (t less the stops already made) * speed.
  double walked_before = 0;  // metres at the end of the last stop made
  double resumed = 0;        // when the walker set off after it (s)
  bool after_stop = false;
  double until = std::numeric_limits<double>::infinity();  // s to the next stop
  bool done = false;
  for (const Stop& stop : w.stops) {
    const double arrive = resumed + (stop.at - walked_before) / w.speed;
    if (t < arrive) {
      until = arrive - t;
      break;
    }
    if (t < arrive + stop.duration) {
      const double in = t - arrive;
      st.distance = stop.at;
      st.moving = false;
      st.paused = true;
      st.gait = 0;
      const double envelope = std::clamp(std::min(in, stop.duration - in), 0.0, 1.0);
      st.lean = stop.sway * std::sin(2 * M_PI * in / stop.sway_period) * envelope;
      done = true;
      break;
    }
    walked_before = stop.at;
    resumed = arrive + stop.duration;
    after_stop = true;
  }
  if (!done) {
    st.distance = walked_before + w.speed * (t - resumed);
    const double since = after_stop ? t - resumed : std::numeric_limits<double>::infinity();
    if (since < kGaitEase || until < kGaitEase)
      st.gait = std::max(0.0, std::min(since, until)) / kGaitEase;
  }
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

double distance_to_point(const Walker& w, std::size_t point, double from) {
  const double len = path_length(w);
  if (w.path.size() < 2 || len <= 0 || point >= w.path.size()) return from;
  double a = 0;  // arc length of the point from path[0]
  for (std::size_t i = 1; i <= point; ++i) a += (w.path[i] - w.path[i - 1]).norm();
  // Candidate positions along the walk: a on each lap; on an open path also
  // 2 len - a (the way back).
  const double lap = w.closed ? len : 2 * len;
  auto first = [&](double pos) {
    double d = pos - w.start_offset;
    d -= lap * std::floor((d - from) / lap);  // the first d >= from
    if (d < from) d += lap;
    return d;
  };
  double best = first(a);
  if (!w.closed) best = std::min(best, first(2 * len - a));
  return best;
}

std::vector<BodyPart> body_parts(const Walker& w, const WalkerState& st) {
  const double H = w.height;
  const Eigen::Vector3d f(std::cos(st.heading), std::sin(st.heading), 0);  // forward
  const Eigen::Vector3d l(-f.y(), f.x(), 0);                                // left
  const Eigen::Vector3d up(0, 0, 1);
  const Eigen::Vector3d base(st.pos.x(), st.pos.y(), 0);
  const double leg = 0.48 * H;
  const double cycle = st.moving ? 2.0 * M_PI * st.distance / (2.0 * w.step_length) : 0.0;
  double swing = st.moving ? 0.45 * std::sin(cycle) : 0.0;  // radians, left leg forward > 0
  if (st.gait != 1.0) swing *= st.gait;
  const double drop = leg * (1.0 - std::cos(swing));
  std::vector<BodyPart> parts;
  auto finish = [&](BodyPart p) {
    if (st.lean != 0) {
      for (auto& q : p.points) q += (st.lean * q.z() / H) * l;  // a shear about the ankles
    }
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
