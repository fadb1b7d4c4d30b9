#include "pomnet/tools/room_edit.hpp"

#include <google/protobuf/io/tokenizer.h>
#include <google/protobuf/text_format.h>

#include <cstdio>
#include <fstream>
#include <sstream>
#include <system_error>

namespace pomnet::tools {
namespace {

namespace fs = std::filesystem;

Result<std::string> read_text(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return Status::error(path.string() + ": cannot open the room file");
  std::ostringstream ss;
  ss << in.rdbuf();
  if (in.bad()) return Status::error(path.string() + ": read error");
  return ss.str();
}

std::string file_text(const RoomEdit& edit, const std::string& writer) {
  const std::string backup = edit.path.filename().string() + ".bak";
  return "# proto-file: common/config/proto/room.proto\n"
         "# proto-message: pomnet.config.Room\n"
         "# Written by " +
         writer + " (comments are not kept: the previous file is " + backup + ").\n\n" +
         config::room_to_text(edit.room);
}

// Keeps protobuf's parser quiet: parse_room reports the errors, with the file.
class Quiet final : public google::protobuf::io::ErrorCollector {
 public:
  void AddError(int, google::protobuf::io::ColumnNumber, const std::string&) override {}
  void AddWarning(int, google::protobuf::io::ColumnNumber, const std::string&) override {}
};

std::string where(const RoomEdit& edit) {
  return edit.path.string() + ": camera \"" + edit.camera().id() + "\"";
}

}  // namespace

Result<RoomEdit> open_room_camera(const fs::path& path, const std::string& camera_id) {
  auto text = read_text(path);
  if (!text) return text.status();
  RoomEdit edit;
  edit.path = path;
  Quiet quiet;
  google::protobuf::TextFormat::Parser parser;
  parser.RecordErrorsTo(&quiet);
  if (!parser.ParseFromString(*text, &edit.room)) {
    // parse_room fails too, and says where.
    auto parsed = config::parse_room(*text, path.string());
    return Status::error(parsed ? path.string() + ": not a valid room description"
                                : parsed.error());
  }
  std::string ids;
  for (int i = 0; i < edit.room.cameras_size(); ++i) {
    if (edit.room.cameras(i).id() == camera_id) {
      edit.camera_index = i;
      return edit;
    }
    ids += (ids.empty() ? "\"" : ", \"") + edit.room.cameras(i).id() + "\"";
  }
  return Status::error(path.string() + ": no camera with id \"" + camera_id + "\" (the room has " +
                       (ids.empty() ? std::string("no cameras") : "cameras " + ids) +
                       "); add a cameras { id: \"" + camera_id + "\" ... } block first");
}

Result<CameraIntrinsics> camera_intrinsics(const RoomEdit& edit) {
  const auto& c = edit.camera();
  std::string missing;
  if (!c.has_image_width() || !c.has_image_height())
    missing = "image_width and image_height";
  else if (!c.has_intrinsics())
    missing = "intrinsics";
  else if (!c.intrinsics().has_fx() || !c.intrinsics().has_fy() || !c.intrinsics().has_cx() ||
           !c.intrinsics().has_cy())
    missing = "intrinsics fx, fy, cx and cy";
  if (!missing.empty())
    return Status::error(
        where(edit) + " has no " + missing +
        " (calibrate them first: pomnet calibrate intrinsics, or pomnet import --calibration)");
  if (!(c.intrinsics().fx() > 0) || !(c.intrinsics().fy() > 0))
    return Status::error(where(edit) + ": intrinsics fx and fy must be > 0");
  const int n = c.distortion_size();
  if (n != 0 && n != 4 && n != 5 && n != 8 && n != 12 && n != 14)
    return Status::error(where(edit) +
                         ": distortion needs 0, 4, 5, 8, 12 or 14 coefficients, got " +
                         std::to_string(n));
  CameraIntrinsics out;
  const auto& in = c.intrinsics();
  out.K = (cv::Mat_<double>(3, 3) << in.fx(), 0, in.cx(), 0, in.fy(), in.cy(), 0, 0, 1);
  out.distortion = cv::Mat(1, n, CV_64F);
  for (int i = 0; i < n; ++i) out.distortion.at<double>(0, i) = c.distortion(i);
  out.image_size = cv::Size(static_cast<int>(c.image_width()), static_cast<int>(c.image_height()));
  return out;
}

void set_image_size(config::Camera& camera, cv::Size size) {
  camera.set_image_width(static_cast<unsigned>(size.width));
  camera.set_image_height(static_cast<unsigned>(size.height));
}

void set_intrinsics(config::Camera& camera, const cv::Mat& K, const cv::Mat& distortion) {
  cv::Mat k;
  K.convertTo(k, CV_64F);
  auto* in = camera.mutable_intrinsics();
  in->set_fx(k.at<double>(0, 0));
  in->set_fy(k.at<double>(1, 1));
  in->set_cx(k.at<double>(0, 2));
  in->set_cy(k.at<double>(1, 2));
  camera.clear_distortion();
  if (distortion.empty()) return;
  cv::Mat d;
  distortion.convertTo(d, CV_64F);
  d = d.reshape(1, 1);
  for (int i = 0; i < d.cols; ++i) camera.add_distortion(d.at<double>(0, i));
}

void set_pose(config::Camera& camera, const cv::Vec3d& rvec, const cv::Vec3d& tvec) {
  auto* pose = camera.mutable_pose();
  pose->Clear();
  for (int i = 0; i < 3; ++i) {
    pose->add_rvec(rvec[i]);
    pose->add_tvec(tvec[i]);
  }
}

std::string camera_to_text(const config::Camera& camera) {
  std::string out;
  google::protobuf::TextFormat::Printer printer;
  printer.SetUseShortRepeatedPrimitives(true);
  printer.SetInitialIndentLevel(1);
  printer.PrintToString(camera, &out);
  return "cameras {\n" + out + "}\n";
}

Result<config::Room> check_room(const RoomEdit& edit) {
  // Messages name fields, not lines: the lines of the new text are not those of the file.
  if (auto valid = config::validate_room(edit.room, edit.path.string()); !valid)
    return Status::error(edit.path.string() +
                         ": the changed room does not validate, so it is not written:\n" +
                         valid.error());
  // What would be written must load as it is.
  auto loaded = config::parse_room(file_text(edit, "pomnet"),
                                   edit.path.string() + " (as it would be written)");
  if (!loaded) return Status::error(loaded.error());
  return loaded;
}

Status save_room(const RoomEdit& edit, const std::string& writer) {
  if (auto loaded = check_room(edit); !loaded) return loaded.status();
  const std::string text = file_text(edit, writer);
  std::error_code ec;
  fs::path backup = edit.path;
  backup += ".bak";
  fs::copy_file(edit.path, backup, fs::copy_options::overwrite_existing, ec);
  if (ec) return Status::error(backup.string() + ": cannot write the backup: " + ec.message());
  fs::path tmp = edit.path;
  tmp += ".tmp";
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    out << text;
    out.close();
    if (!out) {
      fs::remove(tmp, ec);
      return Status::error(tmp.string() + ": cannot write");
    }
  }
  fs::rename(tmp, edit.path, ec);
  if (ec) {
    std::error_code ignored;
    fs::remove(tmp, ignored);
    return Status::error(edit.path.string() + ": cannot replace the room file: " + ec.message());
  }
  return Status::ok_status();
}

Status finish_room_edit(const RoomEdit& edit, bool dry_run, const std::string& writer) {
  const std::string file = edit.path.string();
  std::printf("camera \"%s\" %s:\n%s", edit.camera().id().c_str(),
              dry_run ? "would become" : "is now", camera_to_text(edit.camera()).c_str());
  if (dry_run) {
    if (auto checked = check_room(edit); !checked) return checked.status();
    std::printf("--dry-run: %s not changed\n", file.c_str());
    return Status::ok_status();
  }
  if (Status s = save_room(edit, writer); !s) return s;
  std::printf("wrote %s (the previous file is %s.bak)\n", file.c_str(), file.c_str());
  return Status::ok_status();
}

}  // namespace pomnet::tools
