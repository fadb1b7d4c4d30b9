#include <google/protobuf/io/tokenizer.h>
#include <google/protobuf/text_format.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <functional>
#include <sstream>

#include "pomnet/config/room.hpp"
#include "pomnet/sim/scene.hpp"
#include "pomnet/sim/world.hpp"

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

struct ScenarioLines::Tree {
  google::protobuf::TextFormat::ParseInfoTree root;
};

int ScenarioLines::line_of(std::string_view path) const {
  if (!tree_) return 0;
  const google::protobuf::Descriptor* desc = proto::Scenario::descriptor();
  const google::protobuf::TextFormat::ParseInfoTree* tree = &tree_->root;
  int best = 0;
  while (!path.empty() && tree != nullptr && desc != nullptr) {
    const auto dot = path.find('.');
    std::string_view part = path.substr(0, dot);
    path = dot == std::string_view::npos ? std::string_view{} : path.substr(dot + 1);
    int index = -1;
    if (const auto br = part.find('['); br != std::string_view::npos) {
      index = std::atoi(std::string(part.substr(br + 1)).c_str());
      part = part.substr(0, br);
    }
    const auto* field = desc->FindFieldByName(std::string(part));
    if (field == nullptr) break;
    const int i = field->is_repeated() ? std::max(index, 0) : -1;
    const auto loc = tree->GetLocation(field, i);
    if (loc.line < 0) break;
    best = loc.line + 1;
    if (field->cpp_type() != google::protobuf::FieldDescriptor::CPPTYPE_MESSAGE) break;
    tree = tree->GetTreeForNested(field, i);
    desc = field->message_type();
  }
  return best;
}

Result<ParsedScenario> parse_scenario_with_lines(const std::string& text,
                                                 const std::string& source) {
  ParsedScenario out;
  auto tree = std::make_shared<ScenarioLines::Tree>();
  google::protobuf::TextFormat::Parser parser;
  Collector errors(source);
  parser.RecordErrorsTo(&errors);
  parser.WriteLocationsTo(&tree->root);
  if (!parser.ParseFromString(text, &out.scenario)) {
    return Status::error(errors.text().empty() ? source + ": cannot parse" : errors.text());
  }
  out.lines = ScenarioLines(std::move(tree));
  return out;
}

const ExposureSettings* Scene::exposure_of(const std::string& camera_id) const {
  const ExposureSettings* any = nullptr;
  for (const auto& e : exposure) {
    if (e.camera == camera_id) return &e;
    if (e.camera.empty()) any = &e;
  }
  return any;
}

namespace {

std::string num(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g", v);
  return buf;
}

// Checks and resolves the pauses of person `i` (already otherwise built).
Status add_stops(const proto::Person& p, const std::string& path, const std::string& where,
                 Walker& w,
                 const std::function<Status(const std::string&, const std::string&)>& fail) {
  if (p.pauses_size() > 0 && w.path.size() < 2) {
    return fail(path + ".pauses",
                where + ".pauses: a person with one path point stands still already");
  }
  for (int k = 0; k < p.pauses_size(); ++k) {
    const auto& q = p.pauses(k);
    const std::string kp = path + ".pauses[" + std::to_string(k) + "]";
    const std::string kw = where + ".pauses[" + std::to_string(k) + "]";
    const double previous = w.stops.empty() ? 0.0 : w.stops.back().at;
    Stop stop;
    if (q.has_at() == q.has_at_point())
      return fail(kp, kw + ": give exactly one of at and at_point");
    if (q.has_at()) {
      if (!(q.at() >= 0)) return fail(kp + ".at", kw + ".at: must be >= 0");
      if (q.at() < previous) {
        return fail(kp + ".at",
                    kw + ".at: must be >= the previous pause's (" + num(previous) + " m)");
      }
      stop.at = q.at();
    } else {
      if (q.at_point() < 0 || q.at_point() >= static_cast<int>(w.path.size())) {
        return fail(kp + ".at_point", kw + ".at_point: must be a path index in [0, " +
                                          std::to_string(w.path.size() - 1) + "]");
      }
      // After an earlier pause: the next time the point is reached.
      const double from = w.stops.empty() ? 0.0 : previous + 1e-6;
      stop.at = distance_to_point(w, static_cast<std::size_t>(q.at_point()), from);
    }
    if (!q.has_duration()) return fail(kp, kw + ".duration: required");
    if (!(q.duration() > 0)) return fail(kp + ".duration", kw + ".duration: must be > 0");
    if (!(q.sway() >= 0 && q.sway() <= 0.3))
      return fail(kp + ".sway", kw + ".sway: must be in [0, 0.3] m");
    if (!(q.sway_period() > 0)) return fail(kp + ".sway_period", kw + ".sway_period: must be > 0");
    stop.duration = q.duration();
    stop.sway = q.sway();
    stop.sway_period = q.sway_period();
    w.stops.push_back(stop);
  }
  return Status::ok_status();
}

// Checks and resolves render.lights, light_events, person_shadows and
// auto_exposure into the scene (people already built).
Status add_lighting(const proto::Render& r, Scene& scene,
                    const std::function<Status(const std::string&, const std::string&)>& fail) {
  const auto& g = scene.room.grid();
  const double ceiling = r.ceiling_height();
  if (r.lights_size() == 0) {
    const double zc = ceiling - 0.05;
    const double cy = g.origin_y() + g.size_y() / 2;
    scene.lamps = {Lamp{"light1", {g.origin_x() + g.size_x() * 0.3, cy, zc}, 1.0, 1.0, true},
                   Lamp{"light2", {g.origin_x() + g.size_x() * 0.7, cy, zc}, 1.0, 1.0, true}};
  }
  if (static_cast<std::size_t>(r.lights_size()) > kMaxLamps) {
    return fail("render.lights[" + std::to_string(kMaxLamps) + "]",
                "render.lights: at most " + std::to_string(kMaxLamps) + " lamps");
  }
  for (int i = 0; i < r.lights_size(); ++i) {
    const auto& l = r.lights(i);
    const std::string p = "render.lights[" + std::to_string(i) + "]";
    const std::string w = p + " (\"" + l.name() + "\")";
    if (l.name().empty()) return fail(p + ".name", p + ".name: required");
    for (const auto& o : scene.lamps) {
      if (o.name == l.name()) return fail(p + ".name", w + ".name: used twice");
    }
    if (!l.has_position() || !l.position().has_x() || !l.position().has_y()) {
      return fail(p + ".position", w + ".position: x and y required");
    }
    Lamp lamp;
    lamp.name = l.name();
    lamp.pos = {l.position().x(), l.position().y(),
                l.position().has_z() ? l.position().z() : ceiling - 0.05};
    if (!(lamp.pos.x() > g.origin_x() && lamp.pos.x() < g.origin_x() + g.size_x() &&
          lamp.pos.y() > g.origin_y() && lamp.pos.y() < g.origin_y() + g.size_y())) {
      return fail(p + ".position", w + ".position: must be inside the room (the grid's extent)");
    }
    if (!(lamp.pos.z() > 0.5 && lamp.pos.z() <= ceiling)) {
      return fail(p + ".position.z",
                  w + ".position.z: must be in (0.5, ceiling_height = " + num(ceiling) + "]");
    }
    if (!(l.power() >= 0)) return fail(p + ".power", w + ".power: must be >= 0");
    if (!(l.level() >= 0)) return fail(p + ".level", w + ".level: must be >= 0");
    lamp.power = l.power();
    lamp.level = l.level();
    lamp.person_shadows = l.person_shadows();
    scene.lamps.push_back(std::move(lamp));
  }
  for (int i = 0; i < r.light_events_size(); ++i) {
    const auto& e = r.light_events(i);
    const std::string p = "render.light_events[" + std::to_string(i) + "]";
    LightChange c;
    if (!e.has_time()) return fail(p, p + ".time: required");
    if (!(e.time() >= 0)) return fail(p + ".time", p + ".time: must be >= 0");
    if (!e.has_level()) return fail(p, p + ".level: required");
    if (!(e.level() >= 0 && e.level() <= 10))
      return fail(p + ".level", p + ".level: must be in [0, 10]");
    if (!(e.ramp() >= 0)) return fail(p + ".ramp", p + ".ramp: must be >= 0");
    if (!e.light().empty()) {
      std::string names;
      for (std::size_t k = 0; k < scene.lamps.size(); ++k) {
        if (scene.lamps[k].name == e.light()) c.lamp = static_cast<int>(k);
        names += (k == 0 ? "" : ", ") + scene.lamps[k].name;
      }
      if (c.lamp < 0)
        return fail(p + ".light",
                    p + ".light: no lamp named '" + e.light() + "' (lamps: " + names + ")");
    }
    c.time = e.time();
    c.level = e.level();
    c.ramp = e.ramp();
    for (const auto& o : scene.light_changes) {
      if (o.lamp == c.lamp && o.time > c.time) {
        return fail(p + ".time", p + ".time: before an earlier event for the same " +
                                     std::string(c.lamp < 0 ? "global level" : "lamp") + " (at " +
                                     num(o.time) + " s); write the events in time order");
      }
    }
    scene.light_changes.push_back(c);
  }
  if (r.has_person_shadows()) {
    const auto& sh = r.person_shadows();
    if (!(sh.factor() >= 0 && sh.factor() <= 1)) {
      return fail("render.person_shadows.factor",
                  "render.person_shadows.factor: must be in [0, 1]");
    }
    if (!(sh.softness() >= 0 && sh.softness() <= 1)) {
      return fail("render.person_shadows.softness",
                  "render.person_shadows.softness: must be in [0, 1] m");
    }
    scene.person_shadows = ShadowSettings{sh.factor(), sh.softness(), sh.walls()};
    for (std::size_t k = 0; k < scene.lamps.size(); ++k) {
      const auto& lamp = scene.lamps[k];
      if (!lamp.person_shadows) continue;
      for (const auto& w : scene.people) {
        if (lamp.pos.z() < w.height + 0.05) {
          const std::string p = "render.lights[" + std::to_string(k) + "]";
          return fail(r.lights_size() > 0 ? p + ".position.z" : "render.person_shadows",
                      (r.lights_size() > 0 ? p + ".position.z" : "render.person_shadows") +
                          ": lamp '" + lamp.name + "' at " + num(lamp.pos.z()) +
                          " m is not above " + w.id + "'s head (" + num(w.height) +
                          " m + 0.05): it cannot cast person shadows");
        }
      }
    }
  }
  for (int i = 0; i < r.auto_exposure_size(); ++i) {
    const auto& a = r.auto_exposure(i);
    const std::string p = "render.auto_exposure[" + std::to_string(i) + "]";
    if (!a.camera().empty()) {
      bool found = false;
      for (const auto& c : scene.room.cameras()) found = found || c.id() == a.camera();
      if (!found)
        return fail(p + ".camera", p + ".camera: no camera '" + a.camera() + "' in the room");
    }
    for (const auto& o : scene.exposure) {
      if (o.camera == a.camera()) {
        return fail(p + ".camera",
                    p + ".camera: " +
                        (a.camera().empty() ? std::string("a second entry for all cameras")
                                            : "camera '" + a.camera() + "' named twice"));
      }
    }
    if (a.has_target_mean() && !(a.target_mean() > 0 && a.target_mean() <= 255)) {
      return fail(p + ".target_mean", p + ".target_mean: must be in (0, 255]");
    }
    if (!(a.time_constant() > 0))
      return fail(p + ".time_constant", p + ".time_constant: must be > 0");
    if (!(a.min_gain() > 0)) return fail(p + ".min_gain", p + ".min_gain: must be > 0");
    if (!(a.max_gain() >= a.min_gain()))
      return fail(p + ".max_gain", p + ".max_gain: must be >= min_gain");
    ExposureSettings e;
    e.camera = a.camera();
    if (a.has_target_mean()) e.target_mean = a.target_mean();
    e.time_constant = a.time_constant();
    e.min_gain = a.min_gain();
    e.max_gain = a.max_gain();
    scene.exposure.push_back(std::move(e));
  }
  return Status::ok_status();
}

}  // namespace

Result<Scene> make_scene(const proto::Scenario& sc, config::Room room, const std::string& source,
                         const ScenarioLines& lines) {
  // `path` locates the field for the line number; `what` is the message.
  auto fail = [&](const std::string& path, const std::string& what) {
    const int line = lines.line_of(path);
    return Status::error(source + (line > 0 ? ":" + std::to_string(line) : std::string()) + ": " +
                         what);
  };
  auto err = [&](const std::string& what) { return fail("room", what); };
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
  if (!(sc.duration() > 0)) return fail("duration", "duration must be > 0");
  scene.duration_s = sc.duration();
  scene.seed = sc.seed();
  if (sc.start_time_ns() < 0) return fail("start_time_ns", "start_time_ns must be >= 0");
  scene.start_time_ns = sc.start_time_ns() == 0 ? kDefaultStartTimeNs : sc.start_time_ns();
  for (int i = 0; i < sc.furniture_size(); ++i) {
    const auto& b = sc.furniture(i);
    const std::string path = "furniture[" + std::to_string(i) + "]";
    const std::string where = path + " (\"" + b.name() + "\")";
    if (!b.has_center()) return fail(path, where + ".center: required");
    if (!(b.size_x() > 0) || !(b.size_y() > 0))
      return fail(path, where + ": size_x and size_y must be > 0");
    if (!(b.z_max() > b.z_min())) return fail(path + ".z_max", where + ": z_max must be > z_min");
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
    const std::string path = "people[" + std::to_string(i) + "]";
    const std::string where = path + " (\"" + p.id() + "\")";
    if (p.id().empty()) return fail(path, path + ".id: required");
    for (const auto& w : scene.people) {
      if (w.id == p.id()) return fail(path + ".id", where + ".id: used twice");
    }
    if (p.path_size() == 0) return fail(path, where + ".path: at least one point");
    if (!(p.speed() > 0)) return fail(path + ".speed", where + ".speed: must be > 0");
    if (!(p.height() > 0.5) || !(p.height() < 2.5)) {
      return fail(path + ".height", where + ".height: must be in (0.5, 2.5)");
    }
    if (!(p.step_length() > 0))
      return fail(path + ".step_length", where + ".step_length: must be > 0");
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
        if (c < '0' || c > '9')
          return fail(path + ".tag", where + ".tag: a decimal tag id, not '" + w.tag + "'");
      }
      for (const auto& o : scene.people) {
        if (o.tag == w.tag)
          return fail(path + ".tag", where + ".tag: " + w.tag + " is already worn by " + o.id);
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
    if (Status st = add_stops(p, path, where, w, fail); !st.ok()) return st;
    scene.people.push_back(std::move(w));
  }
  scene.uwb = sc.uwb();
  scene.render = sc.render();
  const auto& u = scene.uwb;
  if (!(u.rate_hz() > 0)) return fail("uwb.rate_hz", "uwb.rate_hz: must be > 0");
  if (!(u.rate_jitter() >= 0 && u.rate_jitter() < 1)) {
    return fail("uwb.rate_jitter", "uwb.rate_jitter: must be in [0, 1)");
  }
  if (!(u.multipath_min() >= 0 && u.multipath_max() >= u.multipath_min())) {
    return fail("uwb.multipath_min", "uwb.multipath_min/max: need 0 <= min <= max");
  }
  if (!(u.dropout_max() >= u.dropout_min() && u.dropout_min() >= 0)) {
    return fail("uwb.dropout_min", "uwb.dropout_min/max: need 0 <= min <= max");
  }
  if (!(u.bias_time_constant() > 0))
    return fail("uwb.bias_time_constant", "uwb.bias_time_constant: must be > 0");
  if (u.sensors_size() > 0) {
    for (const auto& s : u.sensors()) scene.uwb_sensors.emplace_back(s.x(), s.y(), s.z());
  } else {
    for (const auto& c : scene.cameras) scene.uwb_sensors.push_back(c.centre());
  }
  if (!(scene.render.ceiling_height() > 0.5)) {
    return fail("render.ceiling_height", "render.ceiling_height: must be > 0.5");
  }
  if (!(scene.render.noise_sigma() >= 0))
    return fail("render.noise_sigma", "render.noise_sigma: must be >= 0");
  if (!(scene.render.ambient() >= 0 && scene.render.ambient() <= 1)) {
    return fail("render.ambient", "render.ambient: must be in [0, 1]");
  }
  if (Status st = add_lighting(scene.render, scene, fail); !st.ok()) return st;
  return scene;
}

Result<Scene> load_scenario(const std::filesystem::path& path,
                            const std::optional<std::filesystem::path>& room_override) {
  std::ifstream in(path);
  if (!in) return Status::error(path.string() + ": cannot open for reading");
  std::stringstream text;
  text << in.rdbuf();
  auto parsed = parse_scenario_with_lines(text.str(), path.string());
  if (!parsed) return parsed.status();
  const proto::Scenario* sc = &parsed->scenario;
  std::filesystem::path room_path;
  if (room_override) {
    room_path = *room_override;
  } else {
    if (sc->room().empty()) return Status::error(path.string() + ": room: required (a room description file)");
    room_path = path.parent_path() / sc->room();
  }
  auto room = config::load_room(room_path);
  if (!room) return room.status();
  return make_scene(*sc, std::move(room).value(), path.string(), parsed->lines);
}

}  // namespace pomnet::sim
