#include <google/protobuf/io/tokenizer.h>
#include <google/protobuf/text_format.h>

#include <cmath>
#include <fstream>
#include <sstream>

#include "pomnet/config/room.hpp"
#include "pomnet/sim/scene.hpp"

namespace pomnet::sim {
namespace {

cv::Vec3b bgr_of(std::uint32_t rgb) {
  return cv::Vec3b(static_cast<unsigned char>(rgb & 0xff), static_cast<unsigned char>((rgb >> 8) & 0xff),
                   static_cast<unsigned char>((rgb >> 16) & 0xff));
}

class Collector : public google::protobuf::io::ErrorCollector {
 public:
  explicit Collector(std::string source) : source_(std::move(source)) {}
  void AddError(int line, google::protobuf::io::ColumnNumber column, const std::string& message) override {
    add(line, column, message);
  }
  void AddWarning(int line, google::protobuf::io::ColumnNumber column, const std::string& message) override {
    add(line, column, "warning: " + message);
  }
  const std::string& text() const { return text_; }

 private:
  void add(int line, int column, const std::string& message) {
    if (!text_.empty()) text_ += '\n';
    text_ += source_ + ":" + std::to_string(line + 1) + ":" + std::to_string(column + 1) + ": " + message;
  }
  std::string source_;
  std::string text_;
};

}  // namespace

void Solid::set_yaw(double rad) {
  yaw_rad = rad;
  cos_yaw = std::cos(rad);
  sin_yaw = std::sin(rad);
}

std::optional<Solid::Hit> Solid::intersect(const Eigen::Vector3d& origin,
                                           const Eigen::Vector3d& dir) const {
  // Cheap rejection: the ray misses the bounding sphere.
  {
    const Eigen::Vector3d sc(center.x(), center.y(), 0.5 * (z_min + z_max));
    const double r2 = half_x * half_x + half_y * half_y + 0.25 * (z_max - z_min) * (z_max - z_min);
    const Eigen::Vector3d oc = sc - origin;
    const double dd = dir.squaredNorm();
    const double tca = oc.dot(dir);
    if (oc.squaredNorm() - tca * tca / dd > r2) return std::nullopt;
  }
  const double c = cos_yaw, s = sin_yaw;
  // Into the box frame (rotation by -yaw about the centre).
  const Eigen::Vector3d o(c * (origin.x() - center.x()) + s * (origin.y() - center.y()),
                          -s * (origin.x() - center.x()) + c * (origin.y() - center.y()), origin.z());
  const Eigen::Vector3d d(c * dir.x() + s * dir.y(), -s * dir.x() + c * dir.y(), dir.z());
  const double lo[3] = {-half_x, -half_y, z_min};
  const double hi[3] = {half_x, half_y, z_max};
  double t0 = -1e300, t1 = 1e300;
  int axis0 = -1;
  double sign0 = 0;
  for (int a = 0; a < 3; ++a) {
    if (std::abs(d[a]) < 1e-15) {
      if (o[a] < lo[a] || o[a] > hi[a]) return std::nullopt;
      continue;
    }
    double ta = (lo[a] - o[a]) / d[a];
    double tb = (hi[a] - o[a]) / d[a];
    double sgn = -1;  // entering through the low face
    if (ta > tb) {
      std::swap(ta, tb);
      sgn = 1;
    }
    if (ta > t0) {
      t0 = ta;
      axis0 = a;
      sign0 = sgn;
    }
    t1 = std::min(t1, tb);
  }
  if (t0 > t1 || t1 <= 1e-9 || t0 <= 1e-9 || axis0 < 0) return std::nullopt;
  Eigen::Vector3d n_local = Eigen::Vector3d::Zero();
  n_local[axis0] = sign0;
  Hit h;
  h.t = t0;
  h.normal = Eigen::Vector3d(c * n_local.x() - s * n_local.y(), s * n_local.x() + c * n_local.y(), n_local.z());
  h.local = o + t0 * d;
  return h;
}

bool Solid::blocks(const Eigen::Vector3d& a, const Eigen::Vector3d& b) const {
  const auto h = intersect(a, b - a);
  return h && h->t < 1.0;
}

double Scene::fps() const { return cameras.empty() ? 25.0 : room.cameras(0).fps(); }

int Scene::frame_count() const {
  return static_cast<int>(std::floor(duration_s * fps() + 1e-9));
}

TimeNs Scene::frame_time(int frame) const {
  return start_time_ns + static_cast<TimeNs>(std::llround(static_cast<double>(frame) * 1e9 / fps()));
}

Result<proto::Scenario> parse_scenario_text(const std::string& text, const std::string& source) {
  proto::Scenario s;
  google::protobuf::TextFormat::Parser parser;
  Collector errors(source);
  parser.RecordErrorsTo(&errors);
  if (!parser.ParseFromString(text, &s)) {
    return Status::error(errors.text().empty() ? source + ": cannot parse" : errors.text());
  }
  return s;
}

Result<Scene> make_scene(const proto::Scenario& sc, config::Room room, const std::string& source) {
  auto err = [&](const std::string& what) { return Status::error(source + ": " + what); };
  Scene scene;
  auto cams = geometry::cameras_from_config(room);
  if (!cams) return err(cams.error());
  if (cams->empty()) return err("the room has no cameras");
  scene.cameras = std::move(cams).value();
  scene.room = std::move(room);
  for (const auto& c : scene.room.cameras()) {
    if (std::abs(c.fps() - scene.room.cameras(0).fps()) > 1e-9) {
      return err("all cameras must have the same fps (camera '" + c.id() + "')");
    }
  }
  if (!(sc.duration() > 0)) return err("duration must be > 0");
  scene.duration_s = sc.duration();
  scene.seed = sc.seed();
  if (sc.start_time_ns() < 0) return err("start_time_ns must be >= 0");
  scene.start_time_ns = sc.start_time_ns() == 0 ? kDefaultStartTimeNs : sc.start_time_ns();
  for (int i = 0; i < sc.furniture_size(); ++i) {
    const auto& b = sc.furniture(i);
    const std::string where = "furniture[" + std::to_string(i) + "] (\"" + b.name() + "\")";
    if (!b.has_center()) return err(where + ".center: required");
    if (!(b.size_x() > 0) || !(b.size_y() > 0)) return err(where + ": size_x and size_y must be > 0");
    if (!(b.z_max() > b.z_min())) return err(where + ": z_max must be > z_min");
    Solid s;
    s.name = b.name();
    s.center = {b.center().x(), b.center().y()};
    s.half_x = b.size_x() / 2;
    s.half_y = b.size_y() / 2;
    s.z_min = b.z_min();
    s.z_max = b.z_max();
    s.set_yaw(b.yaw_deg() * M_PI / 180.0);
    s.bgr = bgr_of(b.color());
    s.metal = b.metal();
    scene.furniture.push_back(s);
  }
  for (int i = 0; i < sc.people_size(); ++i) {
    const auto& p = sc.people(i);
    const std::string where = "people[" + std::to_string(i) + "] (\"" + p.id() + "\")";
    if (p.id().empty()) return err("people[" + std::to_string(i) + "].id: required");
    for (const auto& w : scene.people) {
      if (w.id == p.id()) return err(where + ".id: used twice");
    }
    if (p.path_size() == 0) return err(where + ".path: at least one point");
    if (!(p.speed() > 0)) return err(where + ".speed: must be > 0");
    if (!(p.height() > 0.5) || !(p.height() < 2.5)) return err(where + ".height: must be in (0.5, 2.5)");
    if (!(p.step_length() > 0)) return err(where + ".step_length: must be > 0");
    Walker w;
    w.id = p.id();
    if (p.has_tag()) {
      w.tag = p.tag() == "none" ? "" : p.tag();
    } else {
      for (const auto& t : scene.room.uwb().tags()) {
        if (t.person() == p.id()) w.tag = t.id();
      }
    }
    if (!w.tag.empty()) {
      for (char c : w.tag) {
        if (c < '0' || c > '9') return err(where + ".tag: a decimal tag id, not '" + w.tag + "'");
      }
      for (const auto& o : scene.people) {
        if (o.tag == w.tag) return err(where + ".tag: " + w.tag + " is already worn by " + o.id);
      }
    }
    for (const auto& q : p.path()) w.path.emplace_back(q.x(), q.y());
    w.closed = p.closed();
    w.speed = p.speed();
    w.start_offset = p.start_offset();
    w.height = p.height();
    w.shoulder_width = p.shoulder_width();
    w.step_length = p.step_length();
    w.shirt_bgr = bgr_of(p.shirt_color());
    w.trousers_bgr = bgr_of(p.trousers_color());
    w.skin_bgr = bgr_of(p.skin_color());
    scene.people.push_back(std::move(w));
  }
  scene.uwb = sc.uwb();
  scene.render = sc.render();
  const auto& u = scene.uwb;
  if (!(u.rate_hz() > 0)) return err("uwb.rate_hz: must be > 0");
  if (!(u.rate_jitter() >= 0 && u.rate_jitter() < 1)) return err("uwb.rate_jitter: must be in [0, 1)");
  if (!(u.multipath_min() >= 0 && u.multipath_max() >= u.multipath_min())) {
    return err("uwb.multipath_min/max: need 0 <= min <= max");
  }
  if (!(u.dropout_max() >= u.dropout_min() && u.dropout_min() >= 0)) {
    return err("uwb.dropout_min/max: need 0 <= min <= max");
  }
  if (!(u.bias_time_constant() > 0)) return err("uwb.bias_time_constant: must be > 0");
  if (u.sensors_size() > 0) {
    for (const auto& s : u.sensors()) scene.uwb_sensors.emplace_back(s.x(), s.y(), s.z());
  } else {
    for (const auto& c : scene.cameras) scene.uwb_sensors.push_back(c.centre());
  }
  if (!(scene.render.ceiling_height() > 0.5)) return err("render.ceiling_height: must be > 0.5");
  if (!(scene.render.noise_sigma() >= 0)) return err("render.noise_sigma: must be >= 0");
  return scene;
}

Result<Scene> load_scenario(const std::filesystem::path& path,
                            const std::optional<std::filesystem::path>& room_override) {
  std::ifstream in(path);
  if (!in) return Status::error(path.string() + ": cannot open for reading");
  std::stringstream text;
  text << in.rdbuf();
  auto sc = parse_scenario_text(text.str(), path.string());
  if (!sc) return sc.status();
  std::filesystem::path room_path;
  if (room_override) {
    room_path = *room_override;
  } else {
    if (sc->room().empty()) return Status::error(path.string() + ": room: required (a room description file)");
    room_path = path.parent_path() / sc->room();
  }
  auto room = config::load_room(room_path);
  if (!room) return room.status();
  return make_scene(*sc, std::move(room).value(), path.string());
}

}  // namespace pomnet::sim
