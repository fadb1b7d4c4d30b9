#pragma once
// Changing one camera's calibration in a room file, for `pomnet calibrate`
// and `pomnet import --calibration`.
//
//   auto edit = open_room_camera("lab.textproto", "door");   // file as written
//   set_intrinsics(edit->camera(), K, dist, size);            // change the block
//   if (Status s = save_room(*edit, "pomnet calibrate"); !s) ...
//
// The file is read without validation or defaults (so a camera that still
// lacks, say, its intrinsics can be completed), and written back only when
// the whole changed room validates as load_room would load it. Writing keeps
// the previous file as FILE.bak and replaces FILE with room_to_text's output
// under a short header: comments and layout are not kept. Every message
// names the file.

#include <filesystem>
#include <opencv2/core.hpp>
#include <string>

#include "pomnet/config/room.hpp"
#include "pomnet/status.hpp"

namespace pomnet::tools {

struct RoomEdit {
  std::filesystem::path path;
  config::Room room;  // as written in the file: no defaults filled in
  int camera_index = -1;

  config::Camera& camera() { return *room.mutable_cameras(camera_index); }
  const config::Camera& camera() const { return room.cameras(camera_index); }
};

// Reads `path` and finds the camera with id `camera_id`. Fails when the file
// cannot be read or parsed ("FILE:line:column: ...") or has no such camera
// (the message lists the ids it has).
Result<RoomEdit> open_room_camera(const std::filesystem::path& path, const std::string& camera_id);

// The camera's calibration in OpenCV form: K 3x3 CV_64F, distortion 1xN
// CV_64F (N = 0 when there is none). Fails, naming the file, the camera and
// the missing field, when the block lacks the image size or intrinsics.
struct CameraIntrinsics {
  cv::Mat K;
  cv::Mat distortion;
  cv::Size image_size;
};
Result<CameraIntrinsics> camera_intrinsics(const RoomEdit& edit);

// Replace image size, intrinsics (K's fx fy cx cy; skew is dropped, as
// everywhere in pomnet) and distortion (any shape, N values) of a block.
void set_image_size(config::Camera& camera, cv::Size size);
void set_intrinsics(config::Camera& camera, const cv::Mat& K, const cv::Mat& distortion);
// Replace the pose (look-at or rvec form) with rvec + tvec (room -> camera,
// metres).
void set_pose(config::Camera& camera, const cv::Vec3d& rvec, const cv::Vec3d& tvec);

// The camera block in text format, for printing.
std::string camera_to_text(const config::Camera& camera);

// Validates the changed room (the text save_room would write, parsed as
// load_room does). Returns the loaded room (defaults filled in).
Result<config::Room> check_room(const RoomEdit& edit);

// check_room, then copies FILE to FILE.bak and writes the room to FILE.
// `writer` (e.g. "pomnet calibrate extrinsics") goes into the header comment.
Status save_room(const RoomEdit& edit, const std::string& writer);

// How every command that changes a camera ends: prints the camera block as
// it now is, then with dry_run only checks the room ("... not changed"),
// otherwise saves it and says so.
Status finish_room_edit(const RoomEdit& edit, bool dry_run, const std::string& writer);

}  // namespace pomnet::tools
