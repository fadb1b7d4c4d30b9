#include "pomnet/config/room.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <initializer_list>
#include <limits>
#include <map>
#include <sstream>
#include <utility>
#include <vector>

#include <google/protobuf/io/tokenizer.h>
#include <google/protobuf/io/zero_copy_stream_impl_lite.h>
#include <google/protobuf/text_format.h>

#include <opencv2/imgcodecs.hpp>

#include "pomnet/geometry/camera_model.hpp"
#include "pomnet/geometry/grid.hpp"
#include "pomnet/geometry/rectangles.hpp"
#include "pomnet/geometry/view_mapper.hpp"

namespace pomnet::config {
namespace {

namespace pb = google::protobuf;
using Tree = pb::TextFormat::ParseInfoTree;

constexpr long kMaxCells = 1'000'000;

// Every check runs (so that a file reports all its problems), left to right:
// the elements of a braced list are evaluated in order.
bool all_of(std::initializer_list<bool> checks) {
  for (bool c : checks)
    if (!c) return false;
  return true;
}

constexpr unsigned kMaxImageSide = 16384;

std::string num(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g", v);
  return buf;
}

bool valid_id(const std::string& id) {
  if (id.empty() || id.size() > 64) return false;
  return std::all_of(id.begin(), id.end(), [](char c) {
    return (c >= 'A' && c <= 'Z') || (c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') || c == '_' ||
           c == '-';
  });
}

// Collects the parser's own errors as "file:line:column: message".
class Collector final : public pb::io::ErrorCollector {
 public:
  explicit Collector(std::string source) : source_(std::move(source)) {}
  void AddError(int line, pb::io::ColumnNumber column, const std::string& message) override {
    errors_.push_back(source_ + ":" + std::to_string(line + 1) + ":" + std::to_string(column + 1) + ": " +
                      message);
  }
  void AddWarning(int, pb::io::ColumnNumber, const std::string&) override {}
  const std::vector<std::string>& errors() const { return errors_; }

 private:
  std::string source_;
  std::vector<std::string> errors_;
};

struct Loc {
  int line = -1;  // 0-based as protobuf reports; -1 = unknown
  int column = -1;
};

// One message of the room being checked: its path ("cameras[1].pose"), its
// parse tree (null when the room was not parsed from text) and where its
// block starts.
struct Scope {
  const pb::Message* msg = nullptr;
  std::string path;
  const Tree* tree = nullptr;
  Loc loc;
  std::string note;  // appended to messages, e.g. (camera "door")
};

class Validator {
 public:
  Validator(std::string source, bool parsed) : source_(std::move(source)), parsed_(parsed) {}

  const std::vector<std::string>& errors() const { return errors_; }

  const pb::FieldDescriptor* field(const Scope& s, const char* name) const {
    return s.msg->GetDescriptor()->FindFieldByName(name);
  }
  bool has(const Scope& s, const char* name) const {
    const auto* f = field(s, name);
    return f->is_repeated() ? s.msg->GetReflection()->FieldSize(*s.msg, f) > 0
                            : s.msg->GetReflection()->HasField(*s.msg, f);
  }
  // Where field `name` (element `index` when repeated) was written; the
  // scope's block when it was not.
  Loc where(const Scope& s, const char* name, int index = -1) const {
    if (s.tree != nullptr) {
      const auto* f = field(s, name);
      auto p = s.tree->GetLocation(f, f->is_repeated() ? std::max(index, 0) : -1);
      // Elements of a list ("[a, b]") have no location of their own: the field's.
      if (p.line < 0 && index > 0) p = s.tree->GetLocation(f, 0);
      if (p.line >= 0) return {p.line, p.column};
    }
    return s.loc;
  }
  std::string join(const Scope& s, const std::string& name) const {
    return s.path.empty() ? name : s.path + "." + name;
  }
  Scope child(const Scope& s, const char* name, int index, const pb::Message& msg) const {
    Scope c;
    c.msg = &msg;
    c.path = join(s, name) + (index >= 0 ? "[" + std::to_string(index) + "]" : "");
    const auto* f = field(s, name);
    if (s.tree != nullptr) c.tree = s.tree->GetTreeForNested(f, f->is_repeated() ? index : -1);
    c.loc = where(s, name, index);
    c.note = s.note;
    return c;
  }

  void error_at(Loc loc, const std::string& path, const std::string& message, const std::string& note) {
    std::string e = source_;
    if (loc.line >= 0) {
      e += ":" + std::to_string(loc.line + 1) + ":" + std::to_string(loc.column + 1);
    } else if (parsed_) {
      e += ":1:1";
    }
    e += ": " + (path.empty() ? std::string("room") : path) + ": " + message;
    if (!note.empty()) e += " " + note;
    errors_.push_back(std::move(e));
  }
  void error(const Scope& s, const char* name, const std::string& message, int index = -1) {
    error_at(where(s, name, index), join(s, name), message, s.note);
  }
  void missing(const Scope& s, const char* name) { error(s, name, "required field is missing"); }

  double number(const Scope& s, const char* name) const {
    const auto* f = field(s, name);
    const auto* r = s.msg->GetReflection();
    switch (f->cpp_type()) {
      case pb::FieldDescriptor::CPPTYPE_DOUBLE: return r->GetDouble(*s.msg, f);
      case pb::FieldDescriptor::CPPTYPE_UINT32: return r->GetUInt32(*s.msg, f);
      default: return std::numeric_limits<double>::quiet_NaN();
    }
  }

  // Checks number field `name` against lo/hi (open or closed ends). A missing
  // field is an error only when required (its default is then checked).
  bool range(const Scope& s, const char* name, double lo, bool lo_open, double hi, bool hi_open,
             bool required = false) {
    if (!has(s, name)) {
      if (required) {
        missing(s, name);
        return false;
      }
    }
    const double v = number(s, name);
    const bool ok = std::isfinite(v) && (lo_open ? v > lo : v >= lo) && (hi_open ? v < hi : v <= hi);
    if (ok) return true;
    std::string what;
    if (std::isinf(hi)) {
      what = std::string("must be ") + (lo_open ? "> " : ">= ") + num(lo);
    } else {
      what = std::string("must be in ") + (lo_open ? "(" : "[") + num(lo) + ", " + num(hi) + (hi_open ? ")" : "]");
    }
    error(s, name, what + ", got " + num(v));
    return false;
  }
  bool positive(const Scope& s, const char* name, bool required = false) {
    return range(s, name, 0, true, kInf, true, required);
  }
  bool finite(const Scope& s, const char* name) {
    const double v = number(s, name);
    if (std::isfinite(v)) return true;
    error(s, name, "must be a finite number, got " + num(v));
    return false;
  }
  bool finite_vec(const Scope& parent, const char* name) {
    if (!has(parent, name)) return true;
    const auto& msg = parent.msg->GetReflection()->GetMessage(*parent.msg, field(parent, name));
    const Scope v = child(parent, name, -1, msg);
    bool ok = true;
    for (const char* c : {"x", "y", "z"}) ok = finite(v, c) && ok;
    return ok;
  }

  static constexpr double kInf = std::numeric_limits<double>::infinity();

 private:
  std::string source_;
  bool parsed_;
  std::vector<std::string> errors_;
};

bool check_grid(Validator& v, const Scope& room_scope, const Room& room) {
  if (!room.has_grid()) {
    v.missing(room_scope, "grid");
    return false;
  }
  const Scope g = v.child(room_scope, "grid", -1, room.grid());
  bool ok = all_of({v.finite(g, "origin_x"), v.finite(g, "origin_y")});
  ok = all_of({v.positive(g, "size_x", true), v.positive(g, "size_y", true),
               v.positive(g, "cell_size", true), ok});
  if (!ok) return false;
  const double cells = std::ceil(room.grid().size_x() / room.grid().cell_size() - 1e-9) *
                       std::ceil(room.grid().size_y() / room.grid().cell_size() - 1e-9);
  if (cells > static_cast<double>(kMaxCells)) {
    v.error(g, "cell_size", "the grid would have " + num(cells) + " cells, more than " +
                                std::to_string(kMaxCells));
    return false;
  }
  return true;
}

bool check_pose(Validator& v, const Scope& cam) {
  const auto& camera = static_cast<const Camera&>(*cam.msg);
  if (!camera.has_pose()) {
    v.missing(cam, "pose");
    return false;
  }
  const Scope p = v.child(cam, "pose", -1, camera.pose());
  const auto& pose = camera.pose();
  const bool look = pose.has_position() || pose.has_look_at() || pose.has_up();
  const bool vecs = pose.rvec_size() > 0 || pose.tvec_size() > 0;
  if (look && vecs) {
    v.error_at(p.loc, p.path, "give either position + look_at (+ up) or rvec + tvec, not both", p.note);
    return false;
  }
  if (!look && !vecs) {
    v.error_at(p.loc, p.path, "give position + look_at (+ up) or rvec + tvec", p.note);
    return false;
  }
  bool ok = true;
  if (look) {
    if (!pose.has_position()) v.error(p, "position", "required with look_at"), ok = false;
    if (!pose.has_look_at()) v.error(p, "look_at", "required with position"), ok = false;
    ok = all_of(
        {v.finite_vec(p, "position"), v.finite_vec(p, "look_at"), v.finite_vec(p, "up"), ok});
    if (!ok) return false;
    auto e3 = [](const Vec3& x) { return Eigen::Vector3d(x.x(), x.y(), x.z()); };
    const Eigen::Vector3d up = pose.has_up() ? e3(pose.up()) : Eigen::Vector3d::UnitZ();
    auto r = geometry::pose_from_look_at(e3(pose.position()), e3(pose.look_at()), up);
    if (!r) {
      v.error(p, r.error().rfind("look_at", 0) == 0 ? "look_at" : (pose.has_up() ? "up" : "look_at"), r.error());
      return false;
    }
    return true;
  }
  for (const char* name : {"rvec", "tvec"}) {
    const int n = name[0] == 'r' ? pose.rvec_size() : pose.tvec_size();
    if (n != 3) {
      v.error(p, name, "needs 3 values, got " + std::to_string(n));
      ok = false;
      continue;
    }
    for (int i = 0; i < 3; ++i) {
      const double x = name[0] == 'r' ? pose.rvec(i) : pose.tvec(i);
      if (!std::isfinite(x)) {
        v.error(p, name, "must be finite numbers, got " + num(x), i);
        ok = false;
      }
    }
  }
  return ok;
}

// Returns true when the camera is complete enough to build a CameraModel.
bool check_camera(Validator& v, const Scope& c, std::map<std::string, Loc>& ids) {
  const auto& cam = static_cast<const Camera&>(*c.msg);
  bool ok = true;
  if (!cam.has_id()) {
    v.missing(c, "id");
    ok = false;
  } else if (!valid_id(cam.id())) {
    v.error(c, "id", "must be 1 to 64 characters of [A-Za-z0-9_-], got \"" + cam.id() + "\"");
    ok = false;
  } else {
    const Loc here = v.where(c, "id");
    auto [it, fresh] = ids.emplace(cam.id(), here);
    if (!fresh) {
      std::string also = it->second.line >= 0 ? " (first at line " + std::to_string(it->second.line + 1) + ")" : "";
      v.error(c, "id", "duplicate camera id \"" + cam.id() + "\"" + also);
      ok = false;
    }
  }
  bool size_ok = v.range(c, "image_width", 1, false, kMaxImageSide, false, true);
  size_ok = v.range(c, "image_height", 1, false, kMaxImageSide, false, true) && size_ok;
  if (cam.has_view_width() != cam.has_view_height()) {
    v.error(c, cam.has_view_width() ? "view_width" : "view_height",
            "set view_width and view_height together (or neither: the image size)");
    ok = false;
  } else if (cam.has_view_width()) {
    bool view_ok = all_of({v.range(c, "view_width", 1, false, kMaxImageSide, false),
                           v.range(c, "view_height", 1, false, kMaxImageSide, false)});
    if (view_ok && size_ok) {
      if (cam.view_width() > cam.image_width())
        v.error(c, "view_width", "view_width " + std::to_string(cam.view_width()) + " is larger than image_width " +
                                     std::to_string(cam.image_width())), view_ok = false;
      if (cam.view_height() > cam.image_height())
        v.error(c, "view_height", "view_height " + std::to_string(cam.view_height()) +
                                      " is larger than image_height " + std::to_string(cam.image_height())),
            view_ok = false;
    }
    ok = view_ok && ok;
  }
  ok = size_ok && ok;
  if (!cam.has_intrinsics()) {
    v.missing(c, "intrinsics");
    ok = false;
  } else {
    const Scope in = v.child(c, "intrinsics", -1, cam.intrinsics());
    bool in_ok = all_of({v.positive(in, "fx", true), v.positive(in, "fy", true)});
    if (size_ok) {
      in_ok = v.range(in, "cx", 0, false, cam.image_width(), false, true) & in_ok;
      in_ok = v.range(in, "cy", 0, false, cam.image_height(), false, true) & in_ok;
    } else {
      in_ok = (v.has(in, "cx") ? v.finite(in, "cx") : (v.missing(in, "cx"), false)) & in_ok;
      in_ok = (v.has(in, "cy") ? v.finite(in, "cy") : (v.missing(in, "cy"), false)) & in_ok;
    }
    ok = in_ok && ok;
  }
  const int nd = cam.distortion_size();
  if (nd != 0 && nd != 4 && nd != 5 && nd != 8 && nd != 12 && nd != 14) {
    v.error(c, "distortion", "needs 0, 4, 5, 8, 12 or 14 coefficients (OpenCV order), got " + std::to_string(nd));
    ok = false;
  } else {
    for (int i = 0; i < nd; ++i)
      if (!std::isfinite(cam.distortion(i))) {
        v.error(c, "distortion", "coefficient " + std::to_string(i) + " must be finite, got " + num(cam.distortion(i)), i);
        ok = false;
      }
  }
  ok = check_pose(v, c) && ok;
  ok = v.positive(c, "fps") && ok;
  return ok;
}

void check_person(Validator& v, const Scope& room_scope, const Room& room) {
  if (!room.has_person()) return;
  const Scope p = v.child(room_scope, "person", -1, room.person());
  v.positive(p, "height");
  v.positive(p, "width");
}

void check_uwb(Validator& v, const Scope& room_scope, const Room& room) {
  if (!room.has_uwb()) return;
  const auto& uwb = room.uwb();
  const Scope u = v.child(room_scope, "uwb", -1, uwb);
  v.finite(u, "yaw_deg");
  v.positive(u, "scale");
  v.finite_vec(u, "translation");
  v.range(u, "margin", 0, false, Validator::kInf, true);
  std::map<std::string, int> ids;
  for (int i = 0; i < uwb.tags_size(); ++i) {
    const Scope t = v.child(u, "tags", i, uwb.tags(i));
    if (!uwb.tags(i).has_id() || uwb.tags(i).id().empty()) {
      v.missing(t, "id");
      continue;
    }
    auto [it, fresh] = ids.emplace(uwb.tags(i).id(), i);
    if (!fresh)
      v.error(t, "id", "duplicate tag id \"" + uwb.tags(i).id() + "\" (also uwb.tags[" + std::to_string(it->second) + "])");
  }
}

void check_fusion(Validator& v, const Scope& room_scope, const Room& room) {
  if (!room.has_fusion()) return;
  const Scope f = v.child(room_scope, "fusion", -1, room.fusion());
  constexpr double inf = Validator::kInf;
  v.range(f, "prior", 0, true, 1, true);
  v.positive(f, "sigma_image_density");
  v.range(f, "unexplained", 0, false, 1, true);
  v.range(f, "smoothing", 0, false, 1, true);
  v.positive(f, "tolerance");
  v.range(f, "stable_iterations", 1, false, inf, true);
  v.range(f, "max_iterations", 1, false, inf, true);
  v.range(f, "proba_ignored", 0, true, 1, false);
  v.range(f, "uwb_alpha", 0, false, inf, true);
  v.positive(f, "uwb_beta");
  v.positive(f, "uwb_window");
  v.range(f, "detection_threshold", 0, true, 1, true);
  if (room.fusion().has_detection_rule() && room.fusion().detection_rule() == Fusion::DETECTION_RULE_UNSET)
    v.error(f, "detection_rule", "must be MASS_PEAKS or COMPONENTS");
  if (room.fusion().has_detection_radius()) v.positive(f, "detection_radius");
  v.positive(f, "detection_mass");
  v.positive(f, "tag_radius");
  if (room.fusion().has_align_tolerance()) v.positive(f, "align_tolerance");
  v.positive(f, "deadline");
}

void check_tracking(Validator& v, const Scope& room_scope, const Room& room) {
  if (!room.has_tracking()) return;
  const Scope t = v.child(room_scope, "tracking", -1, room.tracking());
  constexpr double inf = Validator::kInf;
  v.positive(t, "accel_noise");
  v.positive(t, "detection_sigma");
  v.positive(t, "gate_chi2");
  v.positive(t, "gate_max");
  v.range(t, "confirm_window", 1, false, 32, false);
  v.range(t, "confirm_hits", 1, false, inf, true);
  if (room.tracking().confirm_hits() > room.tracking().confirm_window())
    v.error(t, "confirm_hits", "must be at most confirm_window");
  v.range(t, "lost_after", 0, false, inf, true);
  v.range(t, "delete_after", 0, false, inf, true);
  if (room.tracking().delete_after() < room.tracking().lost_after())
    v.error(t, "delete_after", "must be at least lost_after");
  v.range(t, "tag_max_age", 0, false, inf, true);
}

// A floor region needs a kind and a polygon of at least 3 finite vertices.
void check_floor_regions(Validator& v, const Scope& room_scope, const Room& room) {
  for (int i = 0; i < room.floor_regions_size(); ++i) {
    const auto& region = room.floor_regions(i);
    const Scope r = v.child(room_scope, "floor_regions", i, region);
    if (!region.has_kind() || region.kind() == FloorRegion::KIND_UNSET)
      v.error(r, "kind", region.has_kind() ? "must be NOT_SCORED or NOT_WALKABLE" : "required field is missing");
    const int n = region.polygon_size();
    if (n < 6 || n % 2 != 0) {
      v.error(r, "polygon", "needs x, y pairs of at least 3 vertices, got " + std::to_string(n) + " values");
      continue;
    }
    for (int j = 0; j < n; ++j)
      if (!std::isfinite(region.polygon(j))) {
        v.error(r, "polygon", "must be finite numbers, got " + num(region.polygon(j)), j);
        break;
      }
  }
}

// A camera's valid_mask, if any, must be a readable image of its view or
// captured image size. Relative paths are relative to `base` (the room
// file's folder).
void check_valid_mask(Validator& v, const Scope& c, const Camera& camera, const geometry::CameraModel& model,
                      const std::filesystem::path& base) {
  if (!camera.has_valid_mask()) return;
  if (camera.valid_mask().empty()) {
    v.error(c, "valid_mask", "must name an image file");
    return;
  }
  const std::filesystem::path path = base / camera.valid_mask();
  const cv::Mat image = cv::imread(path.string(), cv::IMREAD_GRAYSCALE);
  if (image.empty()) {
    v.error(c, "valid_mask", "cannot read \"" + path.string() + "\" as an image");
    return;
  }
  auto region = geometry::valid_view_region(model, false, image);
  if (!region) v.error(c, "valid_mask", "\"" + path.string() + "\": " + region.error());
}

// A camera must see at least one grid cell's rectangle.
void check_coverage(Validator& v, const Scope& room_scope, const Room& room, const std::vector<bool>& camera_ok,
                    const std::filesystem::path& base) {
  const auto grid = geometry::grid_from_config(room.grid());
  const auto person = geometry::person_from_config(room.person());
  for (int i = 0; i < room.cameras_size(); ++i) {
    if (!camera_ok[static_cast<std::size_t>(i)]) continue;
    auto cam = geometry::CameraModel::from_config(room.cameras(i));
    Scope c = v.child(room_scope, "cameras", i, room.cameras(i));
    c.note = "(camera \"" + room.cameras(i).id() + "\")";
    if (!cam) {
      v.error_at(c.loc, c.path, cam.error(), c.note);
      continue;
    }
    bool seen = false;
    for (int k = 0; k < grid.count() && !seen; ++k)
      seen = geometry::person_rectangle(*cam, grid.cell_centre(k), person).visible();
    if (!seen)
      v.error(c, "pose", "the camera sees no grid cell: no cell's person rectangle falls in its view "
                         "(check position, look_at and the grid)");
    check_valid_mask(v, c, room.cameras(i), *cam, base);
  }
}

void fill_defaults(Room& room, const std::filesystem::path& base) {
  auto* g = room.mutable_grid();
  g->set_origin_x(g->origin_x());
  g->set_origin_y(g->origin_y());
  double max_fps = 0;
  for (auto& cam : *room.mutable_cameras()) {
    if (!cam.has_view_width()) {
      cam.set_view_width(cam.image_width());
      cam.set_view_height(cam.image_height());
    }
    cam.set_fps(cam.fps());
    max_fps = std::max(max_fps, cam.fps());
    cam.set_valid_from_undistortion(cam.valid_from_undistortion());
    if (cam.has_valid_mask()) cam.set_valid_mask((base / cam.valid_mask()).lexically_normal().string());
    // Only the look-at form has defaults: touching position, look_at or up
    // of an rvec + tvec pose would create them and make it both forms.
    auto* pose = cam.mutable_pose();
    if (pose->has_position()) {
      if (!pose->has_up()) pose->mutable_up()->set_z(1);
      for (auto* v : {pose->mutable_position(), pose->mutable_look_at(), pose->mutable_up()}) {
        v->set_x(v->x());
        v->set_y(v->y());
        v->set_z(v->z());
      }
    }
  }
  auto* p = room.mutable_person();
  p->set_height(p->height());
  p->set_width(p->width());
  auto* u = room.mutable_uwb();
  u->set_yaw_deg(u->yaw_deg());
  u->set_scale(u->scale());
  u->set_margin(u->margin());
  auto* t = u->mutable_translation();
  t->set_x(t->x());
  t->set_y(t->y());
  t->set_z(t->z());
  auto* f = room.mutable_fusion();
  f->set_prior(f->prior());
  f->set_sigma_image_density(f->sigma_image_density());
  f->set_unexplained(f->unexplained());
  f->set_smoothing(f->smoothing());
  f->set_tolerance(f->tolerance());
  f->set_stable_iterations(f->stable_iterations());
  f->set_max_iterations(f->max_iterations());
  f->set_proba_ignored(f->proba_ignored());
  f->set_uwb_enabled(f->uwb_enabled());
  f->set_uwb_alpha(f->uwb_alpha());
  f->set_uwb_beta(f->uwb_beta());
  f->set_uwb_window(f->uwb_window());
  f->set_detection_rule(f->detection_rule());
  if (!f->has_detection_radius()) f->set_detection_radius(p->width());
  f->set_detection_mass(f->detection_mass());
  f->set_detection_threshold(f->detection_threshold());
  f->set_tag_radius(f->tag_radius());
  if (!f->has_align_tolerance()) f->set_align_tolerance(0.5 / max_fps);
  f->set_deadline(f->deadline());
  auto* k = room.mutable_tracking();
  k->set_accel_noise(k->accel_noise());
  k->set_detection_sigma(k->detection_sigma());
  k->set_gate_chi2(k->gate_chi2());
  k->set_gate_max(k->gate_max());
  k->set_confirm_hits(k->confirm_hits());
  k->set_confirm_window(k->confirm_window());
  k->set_lost_after(k->lost_after());
  k->set_delete_after(k->delete_after());
  k->set_tag_max_age(k->tag_max_age());
  k->set_tag_updates_position(k->tag_updates_position());
}

Result<Room> validate(Room room, const std::string& source, const Tree* tree) {
  Validator v(source, tree != nullptr);
  // Files a room names (valid masks) are relative to the room file.
  const std::filesystem::path base = std::filesystem::path(source).parent_path();
  Scope root;
  root.msg = &room;
  root.tree = tree;
  if (tree != nullptr) root.loc = {0, 0};
  if (!room.has_id()) {
    v.missing(root, "id");
  } else if (!valid_id(room.id())) {
    v.error(root, "id", "must be 1 to 64 characters of [A-Za-z0-9_-], got \"" + room.id() + "\"");
  }
  const bool grid_ok = check_grid(v, root, room);
  std::vector<bool> camera_ok(static_cast<std::size_t>(room.cameras_size()));
  if (room.cameras_size() == 0) {
    v.error(root, "cameras", "at least one camera is required");
  }
  std::map<std::string, Loc> ids;
  for (int i = 0; i < room.cameras_size(); ++i) {
    Scope c = v.child(root, "cameras", i, room.cameras(i));
    if (room.cameras(i).has_id()) c.note = "(camera \"" + room.cameras(i).id() + "\")";
    camera_ok[static_cast<std::size_t>(i)] = check_camera(v, c, ids);
  }
  const std::size_t before_person = v.errors().size();
  check_person(v, root, room);
  const bool person_ok = v.errors().size() == before_person;
  check_uwb(v, root, room);
  check_fusion(v, root, room);
  check_tracking(v, root, room);
  check_floor_regions(v, root, room);
  if (grid_ok && person_ok) check_coverage(v, root, room, camera_ok, base);
  if (!v.errors().empty()) {
    std::string all;
    for (const auto& e : v.errors()) all += (all.empty() ? "" : "\n") + e;
    return Status::error(std::move(all));
  }
  fill_defaults(room, base);
  return room;
}

}  // namespace

Result<Room> load_room(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return Status::error(path.string() + ": cannot open the room file");
  std::ostringstream ss;
  ss << in.rdbuf();
  if (in.bad()) return Status::error(path.string() + ": read error");
  return parse_room(ss.str(), path.string());
}

Result<Room> parse_room(std::string_view text, std::string_view source_name) {
  const std::string source(source_name);
  Room room;
  Tree tree;
  Collector collector(source);
  pb::TextFormat::Parser parser;
  parser.RecordErrorsTo(&collector);
  parser.WriteLocationsTo(&tree);
  if (text.size() > static_cast<std::size_t>(std::numeric_limits<int>::max()))
    return Status::error(source + ": file too large");
  pb::io::ArrayInputStream input(text.data(), static_cast<int>(text.size()));
  if (!parser.Parse(&input, &room)) {
    std::string all;
    for (const auto& e : collector.errors()) all += (all.empty() ? "" : "\n") + e;
    if (all.empty()) all = source + ": not a valid room description";
    return Status::error(std::move(all));
  }
  return validate(std::move(room), source, &tree);
}

Result<Room> validate_room(Room room, std::string_view source_name) {
  return validate(std::move(room), std::string(source_name), nullptr);
}

std::string room_to_text(const Room& room) {
  std::string out;
  pb::TextFormat::Printer printer;
  printer.SetUseShortRepeatedPrimitives(true);
  printer.PrintToString(room, &out);
  return out;
}

}  // namespace pomnet::config
