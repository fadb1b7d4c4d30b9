#include "pomnet/sim/render.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>

#include "pomnet/sim/lighting.hpp"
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

// What a ray from the camera sees: the surface's albedo and kind, each
// lamp's diffuse term at level 1 (power * cos / (1 + 0.08 d^2), 0 in a
// furniture shadow) and the furniture depth.
struct RayShade {
  cv::Vec3d albedo{0, 0, 0};
  unsigned char kind = kNothing;
  std::array<double, kMaxLamps> diffuse{};
  double furniture_t = std::numeric_limits<double>::infinity();
};

// The first surface along a ray and the light it gets.
RayShade shade_ray(const Scene& scene, const Eigen::Vector3d& o, const Eigen::Vector3d& d) {
  RayShade out;
  double t_shell = 0;
  int face = -1;
  if (!shell_hit(scene, o, d, t_shell, face)) return out;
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
    out.furniture_t = best;
    out.kind = kFurniture;
    surf.normal = hit.normal;
    const double n = 0.04 * hash_noise(hit.local.x() + 3 * hit.local.z(), hit.local.y() + hit.local.z(), 0.01, 40);
    surf.albedo = v3(hit_solid->bgr) * (1.0 + n);
    if (hit_solid->metal && std::fmod(hit.local.z() + 10.0, 0.38) < 0.012) surf.albedo *= 0.6;  // drawers
  } else {
    out.kind = static_cast<unsigned char>(face);
    surf = shell_surface(scene, p, face);
  }
  out.albedo = surf.albedo;
  for (std::size_t l = 0; l < scene.lamps.size(); ++l) {
    const Lamp& L = scene.lamps[l];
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
    out.diffuse[l] = L.power * lambert / (1.0 + 0.08 * dist * dist);
  }
  return out;
}

// The light on a surface: ambient + (1 - ambient) * 1.3 * the lamps' diffuse
// terms times their levels.
double surface_light(double ambient, const double* diffuse, std::size_t stride,
                     const std::vector<Lamp>& lamps, const double* levels) {
  double sum = 0;
  for (std::size_t l = 0; l < lamps.size(); ++l)
    sum += (levels ? levels[l] : lamps[l].level) * diffuse[l * stride];
  return ambient + (1.0 - ambient) * 1.3 * sum;
}

double grey(const cv::Vec3d& bgr) { return 0.114 * bgr[0] + 0.587 * bgr[1] + 0.299 * bgr[2]; }

// A soft edge: two passes of a (2r + 1) box filter along the rows, then two
// along the columns, borders replicated: close to a Gaussian of
// sigma^2 = 2 r (r + 1) / 3 per axis, and cheaper than cv::GaussianBlur on
// the small images it gets.
void soften(cv::Mat& m, int r, std::vector<int>& line) {
  if (r <= 0) return;
  const int w = 2 * r + 1;
  auto pass = [&](unsigned char* p, int n, std::ptrdiff_t step) {
    line.resize(static_cast<std::size_t>(n));
    for (int i = 0; i < n; ++i) line[i] = p[i * step];
    int sum = 0;
    for (int i = -r; i <= r; ++i) sum += line[std::clamp(i, 0, n - 1)];
    for (int i = 0; i < n; ++i) {
      p[i * step] = static_cast<unsigned char>((sum + w / 2) / w);
      sum += line[std::min(i + r + 1, n - 1)] - line[std::max(i - r, 0)];
    }
  };
  for (int twice = 0; twice < 2; ++twice) {
    for (int v = 0; v < m.rows; ++v) pass(m.ptr<unsigned char>(v), m.cols, 1);
  }
  for (int twice = 0; twice < 2; ++twice) {
    for (int u = 0; u < m.cols; ++u)
      pass(m.ptr<unsigned char>(0) + u, m.rows, static_cast<std::ptrdiff_t>(m.step[0]));
  }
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
    : camera_(scene.cameras.at(camera_index)),
      lamps_(scene.lamps),
      ambient_(scene.render.ambient()),
      shadows_(scene.person_shadows) {
  const int W = camera_.image_width(), H = camera_.image_height();
  const int VW = camera_.view_width(), VH = camera_.view_height();
  const Eigen::Vector3d o = camera_.centre();
  const Eigen::Vector3d zaxis = camera_.R().row(2).transpose();  // camera z in the room frame
  background_.create(H, W, CV_8UC3);
  depth_image_.create(H, W, CV_32F);
  surface_.create(H, W, CV_8UC1);
  const std::size_t nl = lamps_.size();
  const bool keep_light = lamps_change(scene);
  if (keep_light) {
    albedo_.create(H, W, CV_64FC3);
    vignette_.create(H, W, CV_64F);
    for (std::size_t l = 0; l < nl; ++l) lamp_diffuse_.emplace_back(H, W, CV_64F);
  }
  lamp_grey_.assign(nl, 0.0);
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
  const auto& Km = camera_.K();
  double max_x = 0, max_y = 0;  // the widest ray, camera frame x / z and y / z
  double grey_sum = 0;
  for (int v = 0; v < H; ++v) {
    auto* row = background_.ptr<cv::Vec3b>(v);
    auto* drow = depth_image_.ptr<float>(v);
    auto* srow = surface_.ptr<unsigned char>(v);
    for (int u = 0; u < W; ++u) {
      const auto& up = undistorted[static_cast<std::size_t>(v) * W + u];
      max_x = std::max(max_x, std::abs((up.x - Km(0, 2)) / Km(0, 0)));
      max_y = std::max(max_y, std::abs((up.y - Km(1, 2)) / Km(1, 1)));
      const Eigen::Vector2d und(up.x, up.y);
      const Eigen::Vector3d d = ray_of(camera_, und);
      const RayShade rs = shade_ray(scene, o, d);
      const double light = surface_light(ambient_, rs.diffuse.data(), 1, lamps_, nullptr);
      cv::Vec3b c;
      for (int k = 0; k < 3; ++k) c[k] = cv::saturate_cast<unsigned char>(rs.albedo[k] * light);
      const double r = std::hypot(u - W / 2.0, v - H / 2.0) / r_max;
      const double vignette = 1.0 - 0.28 * r * r;
      for (int k = 0; k < 3; ++k) c[k] = cv::saturate_cast<unsigned char>(c[k] * vignette);
      row[u] = c;
      srow[u] = rs.kind;
      drow[u] = std::isfinite(rs.furniture_t) ? static_cast<float>(rs.furniture_t * d.dot(zaxis))
                                              : std::numeric_limits<float>::infinity();
      grey_sum += grey(cv::Vec3d(c[0], c[1], c[2]));
      const double g = grey(rs.albedo) * vignette;
      ambient_grey_ += g * ambient_;
      for (std::size_t l = 0; l < nl; ++l)
        lamp_grey_[l] += g * (1.0 - ambient_) * 1.3 * rs.diffuse[l];
      if (keep_light) {
        albedo_.at<cv::Vec3d>(v, u) = rs.albedo;
        vignette_.at<double>(v, u) = vignette;
        for (std::size_t l = 0; l < nl; ++l) lamp_diffuse_[l].at<double>(v, u) = rs.diffuse[l];
      }
    }
  }
  grey_mean_ = grey_sum / (static_cast<double>(W) * H);
  if (shadows_) {
    const auto& g = scene.room.grid();
    const RoomBox box{g.origin_x(), g.origin_y(), g.origin_x() + g.size_x(),
                      g.origin_y() + g.size_y(), scene.render.ceiling_height()};
    projector_ = std::make_unique<ShadowProjector>(camera_, box, max_x, max_y);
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

double CameraRenderer::mean_grey(const std::vector<double>& lamp_levels) const {
  if (!relit(lamp_levels)) return grey_mean_;
  double at_start = ambient_grey_, now = ambient_grey_;
  for (std::size_t l = 0; l < lamps_.size(); ++l) {
    at_start += lamps_[l].level * lamp_grey_[l];
    now += lamp_levels[l] * lamp_grey_[l];
  }
  return at_start > 0 ? grey_mean_ * now / at_start
                      : now / (static_cast<double>(background_.total()));
}

bool CameraRenderer::relit(const std::vector<double>& lamp_levels) const {
  if (lamp_levels.size() != lamps_.size()) return false;
  for (std::size_t l = 0; l < lamps_.size(); ++l) {
    if (lamp_levels[l] != lamps_[l].level) return true;
  }
  return false;
}

const cv::Mat& CameraRenderer::relit_background(const std::vector<double>& levels) const {
  if (lamp_diffuse_.size() != lamps_.size()) return background_;  // the scene moves no lamp
  if (!relit_.empty() && relit_levels_ == levels) return relit_;
  relit_.create(background_.size(), CV_8UC3);
  const std::size_t nl = lamps_.size();
  std::vector<const double*> rows(nl);
  std::array<double, kMaxLamps> d{};
  for (int v = 0; v < relit_.rows; ++v) {
    const auto* a = albedo_.ptr<cv::Vec3d>(v);
    const auto* vg = vignette_.ptr<double>(v);
    for (std::size_t l = 0; l < nl; ++l) rows[l] = lamp_diffuse_[l].ptr<double>(v);
    auto* out = relit_.ptr<cv::Vec3b>(v);
    for (int u = 0; u < relit_.cols; ++u) {
      for (std::size_t l = 0; l < nl; ++l) d[l] = rows[l][u];
      // As the constructor shades the room, at other levels.
      const double light = surface_light(ambient_, d.data(), 1, lamps_, levels.data());
      cv::Vec3b c;
      for (int k = 0; k < 3; ++k) c[k] = cv::saturate_cast<unsigned char>(a[u][k] * light);
      for (int k = 0; k < 3; ++k) c[k] = cv::saturate_cast<unsigned char>(c[k] * vg[u]);
      out[u] = c;
    }
  }
  relit_levels_ = levels;
  return relit_;
}

double CameraRenderer::part_light_factor(const Eigen::Vector3d& p,
                                         const std::vector<double>& levels) const {
  // The lamps' light on the part, facing up, unshadowed.
  std::array<double, kMaxLamps> d{};
  for (std::size_t l = 0; l < lamps_.size(); ++l) {
    const double dist2 = (lamps_[l].pos - p).squaredNorm();
    d[l] = lamps_[l].power / (1.0 + 0.08 * dist2);
  }
  const double before = surface_light(ambient_, d.data(), 1, lamps_, nullptr);
  const double now = surface_light(ambient_, d.data(), 1, lamps_, levels.data());
  return before > 0 ? now / before : 1.0;
}

void CameraRenderer::draw_shadows(const std::vector<BodyPart>& parts,
                                  const std::vector<double>& levels, cv::Mat& out) const {
  const ShadowSettings& sh = *shadows_;
  const cv::Rect frame(0, 0, out.cols, out.rows);
  if (shadow_alpha_.size() != lamps_.size()) shadow_alpha_.assign(lamps_.size(), cv::Mat());
  if (shadow_scratch_.size() != out.size()) shadow_scratch_ = cv::Mat::zeros(out.size(), CV_8UC1);
  if (shadow_up_.size() != out.size()) shadow_up_ = cv::Mat::zeros(out.size(), CV_8UC1);
  // The people, in the order their parts come.
  std::vector<int> people;
  for (const auto& p : parts) {
    if (std::find(people.begin(), people.end(), p.person) == people.end())
      people.push_back(p.person);
  }
  const double fx = camera_.K()(0, 0);
  for (std::size_t l = 0; l < lamps_.size(); ++l) {
    const Lamp& lamp = lamps_[l];
    const double level = levels.size() == lamps_.size() ? levels[l] : lamp.level;
    const double dark = (1.0 - sh.factor) * std::clamp(level, 0.0, 1.0);
    if (!lamp.person_shadows || !(dark > 0)) continue;
    cv::Mat& alpha = shadow_alpha_[l];
    if (alpha.size() != out.size()) alpha = cv::Mat::zeros(out.size(), CV_8UC1);
    cv::Rect touched;
    for (int person : people) {
      outline_scratch_.clear();
      Eigen::Vector3d ground = Eigen::Vector3d::Zero();
      int n = 0;
      for (const auto& part : parts) {
        if (part.person != person) continue;
        projector_->outlines(part, lamp.pos, sh.walls, outline_scratch_);
        ground += part.centre;
        ++n;
      }
      if (outline_scratch_.empty()) continue;
      ground /= n;
      ground.z() = 0;
      const double depth = std::max(camera_.to_camera(ground).z(), 0.5);
      const double sigma = sh.softness * fx / depth;
      const int margin = static_cast<int>(std::ceil(3 * sigma)) + 2;
      double x0 = 1e9, y0 = 1e9, x1 = -1e9, y1 = -1e9;
      for (const auto& poly : outline_scratch_) {
        for (const auto& q : poly) {
          x0 = std::min(x0, q.x);
          y0 = std::min(y0, q.y);
          x1 = std::max(x1, q.x);
          y1 = std::max(y1, q.y);
        }
      }
      x0 = std::max(x0, -1.0 * margin);
      y0 = std::max(y0, -1.0 * margin);
      x1 = std::min(x1, static_cast<double>(out.cols + margin));
      y1 = std::min(y1, static_cast<double>(out.rows + margin));
      const cv::Rect roi = cv::Rect(static_cast<int>(std::floor(x0)) - margin,
                                    static_cast<int>(std::floor(y0)) - margin,
                                    static_cast<int>(std::ceil(x1 - x0)) + 2 * margin + 2,
                                    static_cast<int>(std::ceil(y1 - y0)) + 2 * margin + 2) &
                           frame;
      if (roi.empty()) continue;
      // Filled and blurred at 1/k of the resolution (the edge is soft: k
      // about sigma / 1.5), then scaled up to the ROI.
      const int k = std::clamp(static_cast<int>(std::lround(sigma / 1.5)), 1, 16);
      const int sw = (roi.width + k - 1) / k, sh_ = (roi.height + k - 1) / k;
      const double scale_x = static_cast<double>(sw) / roi.width,
                   scale_y = static_cast<double>(sh_) / roi.height;
      cv::Mat small = shadow_scratch_(cv::Rect(0, 0, sw, sh_));
      small.setTo(0);
      std::vector<cv::Point> pts;
      for (const auto& poly : outline_scratch_) {
        pts.clear();
        for (const auto& q : poly) {
          // cv::resize's mapping, fixed point with 4 fractional bits; far
          // points clamped (outlines are clipped near the field of view, so
          // this only trims slivers outside the frame).
          const double qx =
              std::clamp((q.x - roi.x + 0.5) * scale_x - 0.5, -4.0 * sw - 8, 5.0 * sw + 8);
          const double qy =
              std::clamp((q.y - roi.y + 0.5) * scale_y - 0.5, -4.0 * sh_ - 8, 5.0 * sh_ + 8);
          pts.emplace_back(static_cast<int>(std::lround(qx * 16)),
                           static_cast<int>(std::lround(qy * 16)));
        }
        const cv::Point* p0 = pts.data();
        const int np = static_cast<int>(pts.size());
        cv::fillPoly(small, &p0, &np, 1, cv::Scalar(255), k > 1 ? cv::LINE_AA : cv::LINE_8, 4);
      }
      // Box radius for sigma / k: 2 r (r + 1) / 3 = (sigma / k)^2.
      const double sk = sigma / k;
      soften(small, static_cast<int>(std::lround((std::sqrt(1.0 + 6.0 * sk * sk) - 1.0) / 2.0)),
             soften_line_);
      cv::Mat a = alpha(roi);
      if (k == 1) {
        cv::max(a, small, a);
      } else {
        cv::resize(small, shadow_up_(cv::Rect(0, 0, roi.width, roi.height)), roi.size(), 0, 0,
                   cv::INTER_LINEAR);
        cv::max(a, shadow_up_(cv::Rect(0, 0, roi.width, roi.height)), a);
      }
      touched |= roi;
    }
    if (touched.empty()) continue;
    // Darken the floor (and walls) under the shadow by 1 - dark * alpha / 255
    // (16-bit fixed point); clear the alpha for the next frame.
    std::array<std::uint32_t, 256> lut{};
    for (int a = 0; a < 256; ++a)
      lut[a] = static_cast<std::uint32_t>(std::lround(65536.0 * (1.0 - dark * a / 255.0)));
    for (int v = touched.y; v < touched.y + touched.height; ++v) {
      auto* am = alpha.ptr<unsigned char>(v);
      const auto* kind = surface_.ptr<unsigned char>(v);
      auto* px = out.ptr<unsigned char>(v);
      for (int u = touched.x; u < touched.x + touched.width; ++u) {
        if (am[u] == 0) continue;
        const unsigned char k = kind[u];
        if (k == kFloor || (sh.walls && k >= kWallX0 && k <= kWallY1)) {
          const std::uint32_t m = lut[am[u]];
          for (int c = 0; c < 3; ++c) {
            auto& b = px[3 * u + c];
            b = static_cast<unsigned char>((b * m + 32768) >> 16);
          }
        }
        am[u] = 0;
      }
    }
  }
}

void CameraRenderer::render_colour(const std::vector<BodyPart>& parts, double gain,
                                   std::uint64_t noise_index, cv::Mat& out) const {
  render_colour(parts, FrameLighting{gain, {}}, noise_index, out);
}

void CameraRenderer::render_colour(const std::vector<BodyPart>& parts, const FrameLighting& light,
                                   std::uint64_t noise_index, cv::Mat& out) const {
  const double gain = light.gain;
  const bool changed = relit(light.lamp_levels);
  const cv::Mat& room = changed ? relit_background(light.lamp_levels) : background_;
  room.convertTo(out, CV_8UC3, gain, 0);
  if (shadows_ && projector_) draw_shadows(parts, light.lamp_levels, out);
  const Eigen::Vector3d cam = camera_.centre();
  const BodyPart* last = nullptr;  // the part whose lamp factor is `factor`
  double factor = 1.0;
  draw_parts(parts, depth_image_, scratch_image_,
             [&](const Eigen::Vector3d& q) { return camera_.project(q); },
             [&](int u, int v, const BodyPart& part) {
               // Lit from above: brighter with height, a little darker with distance.
               double shade = gain * (0.72 + 0.18 * std::min(part.centre.z() / 1.8, 1.0)) /
                              (1.0 + 0.01 * (part.centre - cam).squaredNorm());
               if (changed) {
                 if (last != &part) factor = part_light_factor(part.centre, light.lamp_levels);
                 last = &part;
                 shade *= factor;
               }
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
