#include "pomnet/sim/render.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>

#include "pomnet/sim/rng.hpp"

namespace pomnet::sim {
namespace {

constexpr int kNoisePatterns = 12;
constexpr int kNoiseMargin = 32;

std::uint64_t hash3(std::int64_t a, std::int64_t b, std::int64_t c) {
  std::uint64_t z = static_cast<std::uint64_t>(a) * 0x9E3779B97F4A7C15ULL ^
                    static_cast<std::uint64_t>(b) * 0xC2B2AE3D27D4EB4FULL ^
                    static_cast<std::uint64_t>(c) * 0x165667B19E3779F9ULL;
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
  return z ^ (z >> 31);
}

// A deterministic value in [-1, 1] for a lattice point.
double hash_noise(double x, double y, double cell, int salt) {
  const auto ix = static_cast<std::int64_t>(std::floor(x / cell));
  const auto iy = static_cast<std::int64_t>(std::floor(y / cell));
  return static_cast<double>(hash3(ix, iy, salt) >> 11) * 0x1.0p-52 - 1.0;
}

cv::Vec3d v3(const cv::Vec3b& c) { return cv::Vec3d(c[0], c[1], c[2]); }

struct Surface {
  cv::Vec3d albedo;  // BGR 0..255
  Eigen::Vector3d normal;
};

// The room shell: floor, ceiling, four walls, with their decorations.
Surface shell_surface(const Scene& scene, const Eigen::Vector3d& p, int face) {
  const auto& g = scene.room.grid();
  const double x0 = g.origin_x(), y0 = g.origin_y();
  const double x1 = x0 + g.size_x(), y1 = y0 + g.size_y();
  Surface s;
  switch (face) {
    case 0: {  // floor: 0.5 m carpet tiles
      s.normal = {0, 0, 1};
      const double tile = 0.5;
      const double tx = std::fmod(p.x() - x0 + 100 * tile, tile), ty = std::fmod(p.y() - y0 + 100 * tile, tile);
      const double shade = 1.0 + 0.07 * hash_noise(p.x() - x0, p.y() - y0, tile, 1) +
                           0.05 * hash_noise(p.x(), p.y(), 0.012, 2);
      s.albedo = cv::Vec3d(92, 100, 108) * shade;
      if (tx < 0.012 || ty < 0.012) s.albedo *= 0.75;
      return s;
    }
    case 1:  // ceiling
      s.normal = {0, 0, -1};
      s.albedo = cv::Vec3d(228, 228, 226) * (1.0 + 0.02 * hash_noise(p.x(), p.y(), 0.6, 3));
      if (std::fmod(p.x() - x0 + 60, 0.6) < 0.015 || std::fmod(p.y() - y0 + 60, 0.6) < 0.015) s.albedo *= 0.85;
      return s;
    default:
      break;
  }
  // Walls: 2 x=x0, 3 x=x1, 4 y=y0, 5 y=y1. u runs along the wall.
  const double u = face <= 3 ? p.y() - y0 : p.x() - x0;
  const double z = p.z();
  s.normal = face == 2 ? Eigen::Vector3d(1, 0, 0)
             : face == 3 ? Eigen::Vector3d(-1, 0, 0)
             : face == 4 ? Eigen::Vector3d(0, 1, 0)
                         : Eigen::Vector3d(0, -1, 0);
  const double len = face <= 3 ? y1 - y0 : x1 - x0;
  s.albedo = cv::Vec3d(196, 208, 214) * (1.0 + 0.015 * hash_noise(u, z, 0.02, 10 + face));
  if (z < 0.09) s.albedo = cv::Vec3d(58, 60, 64);
  // Decorations, relative to the wall's length.
  auto in = [&](double ua, double ub, double za, double zb) {
    return u >= ua * len && u <= ub * len && z >= za && z <= zb;
  };
  if (face == 2 && in(0.80, 0.94, 0.0, 2.05)) {  // a wooden door
    s.albedo = cv::Vec3d(50, 90, 140) * (1.0 + 0.06 * hash_noise(u * 8, z, 0.03, 20));
    if (in(0.81, 0.815, 0.95, 1.05)) s.albedo = cv::Vec3d(180, 180, 180);
  } else if (face == 5 && in(0.33, 0.63, 0.9, 2.0)) {  // a whiteboard with a frame
    s.albedo = in(0.335, 0.625, 0.92, 1.98) ? cv::Vec3d(242, 242, 240) : cv::Vec3d(150, 150, 150);
    if (in(0.40, 0.55, 1.40, 1.43) || in(0.40, 0.48, 1.60, 1.63)) s.albedo = cv::Vec3d(140, 60, 40);
  } else if (face == 3 && in(0.62, 0.88, 0.9, 2.2)) {  // a window
    s.albedo = in(0.625, 0.875, 0.93, 2.17) ? cv::Vec3d(235, 222, 205) : cv::Vec3d(230, 230, 230);
    if (std::abs(u - 0.75 * len) < 0.02) s.albedo = cv::Vec3d(230, 230, 230);
  } else if (face == 4 && in(0.15, 0.24, 1.2, 1.95)) {  // a poster
    s.albedo = cv::Vec3d(60, 70, 170) * (1.0 + 0.2 * hash_noise(u, z, 0.15, 30));
  }
  return s;
}

// The exit of a ray from inside the room box: t and the face (0 floor,
// 1 ceiling, 2..5 walls).
bool shell_hit(const Scene& scene, const Eigen::Vector3d& o, const Eigen::Vector3d& d, double& t,
               int& face) {
  const auto& g = scene.room.grid();
  const double lo[3] = {g.origin_x(), g.origin_y(), 0.0};
  const double hi[3] = {g.origin_x() + g.size_x(), g.origin_y() + g.size_y(),
                        scene.render.ceiling_height()};
  t = std::numeric_limits<double>::infinity();
  face = -1;
  const int faces_lo[3] = {2, 4, 0};
  const int faces_hi[3] = {3, 5, 1};
  for (int a = 0; a < 3; ++a) {
    if (d[a] > 1e-12) {
      const double ta = (hi[a] - o[a]) / d[a];
      if (ta > 0 && ta < t) {
        t = ta;
        face = faces_hi[a];
      }
    } else if (d[a] < -1e-12) {
      const double ta = (lo[a] - o[a]) / d[a];
      if (ta > 0 && ta < t) {
        t = ta;
        face = faces_lo[a];
      }
    }
  }
  return face >= 0;
}

struct Light {
  Eigen::Vector3d pos;
  double power;
};

std::vector<Light> lights_of(const Scene& scene) {
  const auto& g = scene.room.grid();
  const double zc = scene.render.ceiling_height() - 0.05;
  const double cy = g.origin_y() + g.size_y() / 2;
  return {Light{{g.origin_x() + g.size_x() * 0.3, cy, zc}, 1.0},
          Light{{g.origin_x() + g.size_x() * 0.7, cy, zc}, 1.0}};
}

// Colour of the first surface along a ray and the furniture depth (camera z)
// if furniture was hit.
cv::Vec3b shade_ray(const Scene& scene, const std::vector<Light>& lights, const Eigen::Vector3d& o,
                    const Eigen::Vector3d& d, double& furniture_t) {
  double t_shell = 0;
  int face = -1;
  if (!shell_hit(scene, o, d, t_shell, face)) {
    furniture_t = std::numeric_limits<double>::infinity();
    return cv::Vec3b(0, 0, 0);
  }
  double best = t_shell;
  const Solid* hit_solid = nullptr;
  Solid::Hit hit;
  for (const auto& s : scene.furniture) {
    if (auto h = s.intersect(o, d); h && h->t < best) {
      best = h->t;
      hit_solid = &s;
      hit = *h;
    }
  }
  const Eigen::Vector3d p = o + best * d;
  Surface surf;
  if (hit_solid != nullptr) {
    furniture_t = best;
    surf.normal = hit.normal;
    const double n = 0.04 * hash_noise(hit.local.x() + 3 * hit.local.z(), hit.local.y() + hit.local.z(), 0.01, 40);
    surf.albedo = v3(hit_solid->bgr) * (1.0 + n);
    if (hit_solid->metal && std::fmod(hit.local.z() + 10.0, 0.38) < 0.012) surf.albedo *= 0.6;  // drawers
  } else {
    furniture_t = std::numeric_limits<double>::infinity();
    surf = shell_surface(scene, p, face);
  }
  const double ambient = scene.render.ambient();
  double diffuse = 0;
  for (const auto& L : lights) {
    Eigen::Vector3d to = L.pos - p;
    const double dist = to.norm();
    to /= dist;
    double lambert = surf.normal.dot(to);
    if (lambert <= 0) continue;
    bool shadow = false;
    const Eigen::Vector3d start = p + 1e-4 * surf.normal;
    for (const auto& s : scene.furniture) {
      if (&s != hit_solid && s.blocks(start, L.pos)) {
        shadow = true;
        break;
      }
    }
    if (shadow) continue;
    diffuse += L.power * lambert / (1.0 + 0.08 * dist * dist);
  }
  const double light = ambient + (1.0 - ambient) * 1.3 * diffuse;
  cv::Vec3b out;
  for (int k = 0; k < 3; ++k) out[k] = cv::saturate_cast<unsigned char>(surf.albedo[k] * light);
  return out;
}

Eigen::Vector3d ray_of(const geometry::CameraModel& cam, const Eigen::Vector2d& undistorted) {
  const auto& K = cam.K();
  const Eigen::Vector3d dc((undistorted.x() - K(0, 2)) / K(0, 0), (undistorted.y() - K(1, 2)) / K(1, 1), 1.0);
  return (cam.R().transpose() * dc).normalized();
}

}  // namespace

double lighting_gain(const Scene& scene, std::size_t camera_index, double t) {
  const double period = scene.render.lighting_period();
  const double phase = 1.7 * static_cast<double>(camera_index) + static_cast<double>(scene.seed % 97) * 0.1;
  return 1.0 + scene.render.lighting_drift() *
                   (0.8 * std::sin(2 * M_PI * t / period + phase) +
                    0.2 * std::sin(2 * M_PI * t / (0.37 * period) + 2 * phase));
}

CameraRenderer::CameraRenderer(const Scene& scene, std::size_t camera_index)
    : camera_(scene.cameras.at(camera_index)) {
  const int W = camera_.image_width(), H = camera_.image_height();
  const int VW = camera_.view_width(), VH = camera_.view_height();
  const Eigen::Vector3d o = camera_.centre();
  const auto lights = lights_of(scene);
  const Eigen::Vector3d zaxis = camera_.R().row(2).transpose();  // camera z in the room frame
  background_.create(H, W, CV_8UC3);
  depth_image_.create(H, W, CV_32F);
  const double r_max = std::hypot(W / 2.0, H / 2.0);
  // Every captured pixel undistorted in one call (as CameraModel::undistort_pixel does one by one).
  std::vector<cv::Point2d> pixels, undistorted;
  pixels.reserve(static_cast<std::size_t>(W) * H);
  for (int v = 0; v < H; ++v) {
    for (int u = 0; u < W; ++u) pixels.emplace_back(u, v);
  }
  const bool distorted = cv::countNonZero(camera_.distortion_cv() != 0) > 0;
  if (distorted) {
    const cv::Mat K = camera_.camera_matrix_cv();
    cv::undistortPoints(pixels, undistorted, K, camera_.distortion_cv(), cv::noArray(), K,
                        cv::TermCriteria(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, 50, 1e-12));
  } else {
    undistorted = pixels;
  }
  for (int v = 0; v < H; ++v) {
    auto* row = background_.ptr<cv::Vec3b>(v);
    auto* drow = depth_image_.ptr<float>(v);
    for (int u = 0; u < W; ++u) {
      const auto& up = undistorted[static_cast<std::size_t>(v) * W + u];
      const Eigen::Vector2d und(up.x, up.y);
      const Eigen::Vector3d d = ray_of(camera_, und);
      double ft = 0;
      cv::Vec3b c = shade_ray(scene, lights, o, d, ft);
      const double r = std::hypot(u - W / 2.0, v - H / 2.0) / r_max;
      const double vignette = 1.0 - 0.28 * r * r;
      for (int k = 0; k < 3; ++k) c[k] = cv::saturate_cast<unsigned char>(c[k] * vignette);
      row[u] = c;
      drow[u] = std::isfinite(ft) ? static_cast<float>(ft * d.dot(zaxis)) : std::numeric_limits<float>::infinity();
    }
  }
  depth_view_.create(VH, VW, CV_32F);
  for (int v = 0; v < VH; ++v) {
    auto* drow = depth_view_.ptr<float>(v);
    for (int u = 0; u < VW; ++u) {
      const Eigen::Vector3d d = ray_of(camera_, camera_.from_view(Eigen::Vector2d(u, v)));
      double best = std::numeric_limits<double>::infinity();
      for (const auto& s : scene.furniture) {
        if (auto h = s.intersect(o, d); h && h->t < best) best = h->t;
      }
      drow[u] = std::isfinite(best) ? static_cast<float>(best * d.dot(zaxis)) : std::numeric_limits<float>::infinity();
    }
  }
  // Sensor noise patterns: Gaussian, split into positive and negative parts
  // so that adding them saturates like a sensor.
  Rng rng = Rng(scene.seed).fork(1000 + camera_index);
  const double sigma = scene.render.noise_sigma();
  for (int k = 0; k < kNoisePatterns; ++k) {
    // kNoiseMargin larger than the frame: each frame takes a shifted window.
    cv::Mat plus(H + kNoiseMargin, W + kNoiseMargin, CV_8UC3), minus(plus.size(), CV_8UC3);
    auto* pp = plus.ptr<unsigned char>();
    auto* pm = minus.ptr<unsigned char>();
    const std::size_t n = plus.total() * 3;
    for (std::size_t i = 0; i < n; ++i) {
      const double x = std::round(rng.normal() * sigma);
      pp[i] = cv::saturate_cast<unsigned char>(x > 0 ? x : 0);
      pm[i] = cv::saturate_cast<unsigned char>(x < 0 ? -x : 0);
    }
    noise_plus_.push_back(plus);
    noise_minus_.push_back(minus);
  }
}

template <typename Project, typename Write>
void CameraRenderer::draw_parts(const std::vector<BodyPart>& parts, const cv::Mat& depth,
                                cv::Mat& scratch, Project project, Write write) const {
  const cv::Size size = depth.size();
  const Eigen::Vector3d zaxis = camera_.R().row(2).transpose();
  const double zoff = camera_.t().z();
  std::vector<std::pair<double, std::size_t>> order;
  order.reserve(parts.size());
  for (std::size_t i = 0; i < parts.size(); ++i) order.emplace_back(parts[i].centre.dot(zaxis) + zoff, i);
  std::sort(order.begin(), order.end(), [](const auto& a, const auto& b) {
    return a.first > b.first || (a.first == b.first && a.second < b.second);
  });
  std::vector<cv::Point> pts, hull;
  if (scratch.size() != size) scratch = cv::Mat::zeros(size, CV_8UC1);
  const cv::Rect frame(0, 0, size.width, size.height);
  for (const auto& [z, idx] : order) {
    if (z <= 0.05) continue;
    const BodyPart& part = parts[idx];
    pts.clear();
    bool ok = true;
    for (const auto& q : part.points) {
      const auto px = project(q);
      if (!px) {
        ok = false;
        break;
      }
      // Fixed point with 4 fractional bits for fillConvexPoly's shift.
      pts.emplace_back(static_cast<int>(std::lround(px->x() * 16)), static_cast<int>(std::lround(px->y() * 16)));
    }
    if (!ok || pts.size() < 3) continue;
    cv::convexHull(pts, hull);
    cv::Rect box = cv::boundingRect(hull);
    box = cv::Rect(box.x / 16 - 1, box.y / 16 - 1, box.width / 16 + 3, box.height / 16 + 3) & frame;
    if (box.empty()) continue;
    cv::Mat roi = scratch(box);
    roi.setTo(0);
    for (auto& p : hull) p -= cv::Point(box.x * 16, box.y * 16);
    cv::fillConvexPoly(roi, hull, cv::Scalar(255), cv::LINE_8, 4);
    const float zf = static_cast<float>(z);
    for (int v = 0; v < box.height; ++v) {
      const auto* m = roi.ptr<unsigned char>(v);
      const auto* d = depth.ptr<float>(box.y + v) + box.x;
      for (int u = 0; u < box.width; ++u) {
        if (m[u] != 0 && zf < d[u]) write(box.x + u, box.y + v, part);
      }
    }
  }
}

void CameraRenderer::render_colour(const std::vector<BodyPart>& parts, double gain,
                                   std::uint64_t noise_index, cv::Mat& out) const {
  background_.convertTo(out, CV_8UC3, gain, 0);
  const Eigen::Vector3d cam = camera_.centre();
  draw_parts(parts, depth_image_, scratch_image_,
             [&](const Eigen::Vector3d& q) { return camera_.project(q); },
             [&](int u, int v, const BodyPart& part) {
               // Lit from above: brighter with height, a little darker with distance.
               const double shade = gain * (0.72 + 0.18 * std::min(part.centre.z() / 1.8, 1.0)) /
                                    (1.0 + 0.01 * (part.centre - cam).squaredNorm());
               auto& px = out.at<cv::Vec3b>(v, u);
               for (int k = 0; k < 3; ++k) px[k] = cv::saturate_cast<unsigned char>(part.bgr[k] * shade * 1.15);
             });
  if (!noise_plus_.empty()) {
    const std::size_t k = noise_index % noise_plus_.size();
    const cv::Rect window(static_cast<int>((noise_index >> 16) % kNoiseMargin),
                          static_cast<int>((noise_index >> 32) % kNoiseMargin), out.cols, out.rows);
    cv::add(out, noise_plus_[k](window), out);
    cv::subtract(out, noise_minus_[k](window), out);
  }
}

void CameraRenderer::render_mask(const std::vector<BodyPart>& parts, cv::Mat& out) const {
  out.create(depth_view_.size(), CV_8UC1);
  out.setTo(0);
  draw_parts(parts, depth_view_, scratch_view_,
             [&](const Eigen::Vector3d& q) -> std::optional<Eigen::Vector2d> {
               const auto p = camera_.project_undistorted(q);
               if (!p) return std::nullopt;
               return camera_.to_view(*p);
             },
             [&](int u, int v, const BodyPart&) { out.at<unsigned char>(v, u) = 255; });
}

}  // namespace pomnet::sim
