#pragma once
// The simulator: renders every camera's frames, the silhouette masks, the
// ground truth and the UWB readings of a scene, and writes them to a folder.
//
// Output folder (all times UTC ns, shared: frame f is at
// start_time_ns + round(f * 1e9 / fps) in every file):
//   manifest.txt          what was simulated (key: value lines; pauses,
//                         light_events, person_shadows, auto_exposure only
//                         when the scenario sets them)
//   frames.csv            frame,time_ns
//   truth.csv             frame,time_ns,person,tag,x,y   (ground points, room m;
//                         person: Person.id, tag: the UWB tag id worn, empty
//                         when none; paused people stay in it, standing)
//   uwb.csv               tag,time_ns,x,y,z,sigma        (RTLS frame)
//   video/<camera>.avi    captured colour video, MJPG (unless no video)
//   frames/<camera>/<frame:06>.png   the same frames as PNG (when asked)
//   masks/<camera>/<frame:06>.png    ideal silhouettes, undistorted POM view,
//                                    0 / 255 (unless no masks)

#include <cstddef>
#include <filesystem>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "pomnet/clock.hpp"
#include "pomnet/metrics/types.hpp"
#include "pomnet/sim/render.hpp"
#include "pomnet/sim/scene.hpp"
#include "pomnet/sim/uwb_sim.hpp"
#include "pomnet/sim/world.hpp"
#include "pomnet/status.hpp"

namespace pomnet::sim {

class Simulator {
 public:
  // Ray-casts each camera's static room (about a second for four 640x480
  // cameras), draws all UWB readings and runs the cameras' auto-exposure
  // over every frame.
  explicit Simulator(Scene scene);

  const Scene& scene() const { return scene_; }
  int frame_count() const { return scene_.frame_count(); }
  std::size_t camera_count() const { return renderers_.size(); }
  const CameraRenderer& renderer(std::size_t camera) const { return *renderers_.at(camera); }

  // Where everyone is at a frame.
  metrics::TruthFrame truth(int frame) const;
  // Everyone's body parts at a frame (BodyPart::person set).
  std::vector<BodyPart> parts(int frame) const;
  // One camera's light at a frame: lighting drift x global level x
  // auto-exposure gain, and the lamps' levels.
  FrameLighting lighting(int frame, std::size_t camera) const;
  // The camera's auto-exposure gain at a frame (1 without auto-exposure;
  // frames past the end keep the last gain).
  double exposure_gain(int frame, std::size_t camera) const;
  // One camera's captured colour frame and ideal mask. Safe to call from one
  // thread per camera at a time.
  void render_colour(int frame, std::size_t camera, const std::vector<BodyPart>& parts, cv::Mat& out) const;
  void render_mask(int frame, std::size_t camera, const std::vector<BodyPart>& parts, cv::Mat& out) const;
  const std::vector<UwbReading>& uwb() const { return uwb_; }

 private:
  Scene scene_;
  std::vector<std::unique_ptr<CameraRenderer>> renderers_;
  std::vector<UwbReading> uwb_;
  std::vector<std::vector<double>> exposure_;  // per camera, per frame; empty: fixed gain
};

struct OutputOptions {
  std::filesystem::path out_dir;  // created if needed
  bool video = true;              // video/<camera>.avi
  bool png = false;               // frames/<camera>/*.png (slow)
  bool masks = true;              // masks/<camera>/*.png
  // "host:port": also send each UWB reading as a UDP location packet, paced
  // in real time by the clock (reading time - start time after the run's start).
  std::string uwb_udp;
  int threads = 0;  // rendering threads (OpenCV's pool); 0 = OpenCV's default
  // Called after each frame set with (frames done, total).
  std::function<void(int, int)> progress;
};

struct RunStats {
  int frames = 0;
  std::size_t cameras = 0;
  double render_seconds = 0;  // the frame loop: render, encode, write
  std::size_t uwb_readings = 0;
  std::size_t udp_packets = 0;
  double camera_frames_per_second() const {
    return render_seconds > 0 ? static_cast<double>(frames) * static_cast<double>(cameras) / render_seconds : 0;
  }
};

// Writes the output folder. Fails (without throwing) on an unwritable folder,
// a video file OpenCV cannot open, or a bad UDP destination.
Result<RunStats> run_simulation(const Simulator& sim, const OutputOptions& options, Clock& clock);

}  // namespace pomnet::sim
