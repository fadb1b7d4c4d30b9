#pragma once
// The background model of an edge camera, at processing size: OpenCV's MOG2
// or KNN, made to hold up in real scenes (settings: pipeline_options.hpp).
// Pure: OpenCV only.
//
// Phases: warm-up (the first warmup_frames frames) and relearn (after a
// lighting change, relearn_seconds long) only train the model, with OpenCV's
// fast schedule unless a learning rate is set; then running, per frame:
//   classify():
//     1. gain: g = the median of (b + g + r of the frame) / (b + g + r of the
//        background image) over a grid of every 4th pixel that was not held
//        as foreground in the last frame (saturated and very dark pixels
//        left out; the median ignores people who have just come in); with
//        gain_compensation the frame is divided by g (lighting drift,
//        auto-exposure);
//     2. classification without learning (learning rate 0; KNN, and MOG2
//        without selective update: with the running rate, the update
//        itself); shadow detection on, shadow threshold shadow_ratio_min,
//        shadow value 127, dropped;
//     3. soft shadows: foreground pixels darker than the background image by
//        a ratio in [shadow_ratio_min, shadow_ratio_max] with nearly its
//        chromaticity are dropped;
//     4. lighting change: g out of [1 / (1 + lighting_gain), 1 + lighting_gain]
//        or a foreground share above lighting_share: the model restarts from
//        this frame (relearn phase).
//   update(foreground), with the caller's cleaned-up mask:
//     5. selective update: the model learns the frame where there is no
//        foreground and the background image where there is (dilated by one
//        pixel), i.e. it does not learn the people; a pixel foreground without
//        a break for still_seconds is learned as it is. still_seconds <= 0,
//        or KNN: the model learns the frame everywhere in step 2, and step 6
//        is off. (KNN replaces its samples on a schedule of frame counters
//        that runs in every pass whatever the rate: a classification pass
//        would learn the people; measured, recall fell from 0.78 to 0.58.)
//     6. ghosts: where something the model had learned has gone (a person
//        standing through the warm-up, a chair moved away), the frame shows
//        the true background and the blob is a ghost; held, it would stay
//        for still_seconds. Every 5th frame, each blob with pixels held for
//        1 s or more is tested: when the background image has 1.5 times more
//        edge (Sobel |dx| + |dy|, summed over b, g, r) than the frame along the blob's
//        outline, the outline is the model's, not the scene's: the blob is a
//        ghost and is learned at once (a person standing still has their
//        outline in the frame).
// Times are the frames' times in seconds (any origin, not decreasing).

#include <cstdint>
#include <vector>

#include <opencv2/core.hpp>
#include <opencv2/video/background_segm.hpp>

#include "pomnet/edge_camera/pipeline_options.hpp"
#include "pomnet/status.hpp"

namespace pomnet::edge_camera {

enum class BackgroundPhase { kWarmup, kRelearn, kRunning };

struct Classification {
  BackgroundPhase phase = BackgroundPhase::kWarmup;  // kRunning: the mask holds the foreground
  bool lighting_change = false;  // this frame was found to be a lighting change (the relearn starts)
  double gain = 1;               // the frame's brightness ratio to the background image
  double share = 0;              // foreground share of the image (after shadows)
  int soft_shadow_pixels = 0;    // foreground pixels dropped by step 3
};

class BackgroundModel {
 public:
  BackgroundModel() = default;
  // size: the processing size. The options must be valid (validate()).
  BackgroundModel(cv::Size size, const PipelineOptions& options);

  // frame: BGR, 8-bit, processing size. When the result is kRunning, `mask`
  // (CV_8UC1 0/255) is the foreground with shadows removed; call update()
  // next with the cleaned-up mask. In the other phases the model has learned
  // the frame already and `mask` is left as it is.
  Classification classify(const cv::Mat& frame, double t_s, cv::Mat& mask);
  // After a kRunning classify(): learn that frame except under `foreground`
  // (CV_8UC1, non-zero = foreground, processing size).
  void update(const cv::Mat& foreground, double t_s);

  BackgroundPhase phase() const { return phase_; }
  // The background image (BGR; empty before the first frame): read from the
  // model every frame in warm-up and relearn, every 4th frame while running.
  const cv::Mat& background_image() const { return background_; }
  // The last frame classified, after gain compensation.
  const cv::Mat& compensated() const { return input_; }
  // Pixels whose learning is held back by the last update() (0/255).
  const cv::Mat& held() const { return held_; }
  std::uint64_t lighting_changes() const { return lighting_changes_; }
  // Blobs found to be ghosts (step 6) since the start.
  std::uint64_t ghosts() const { return ghosts_; }

 private:
  bool selective_update() const;
  double running_rate() const;
  double estimate_gain(const cv::Mat& frame);
  int drop_soft_shadows(const cv::Mat& frame, cv::Mat& mask) const;
  void restart(const cv::Mat& frame, double t_s);
  int release_ghosts(const cv::Mat& foreground, float t);

  PipelineOptions options_;
  cv::Size size_;
  cv::Ptr<cv::BackgroundSubtractor> subtractor_;
  BackgroundPhase phase_ = BackgroundPhase::kWarmup;
  std::uint64_t frames_ = 0;       // frames seen
  double relearn_until_s_ = 0;
  std::uint64_t lighting_changes_ = 0;
  std::uint64_t updates_ = 0;
  std::uint64_t ghosts_ = 0;
  double origin_s_ = -1;           // time of the first frame
  bool learned_ = false;           // classify() has learned the frame already: update() only notes the mask
  // Buffers reused frame to frame.
  cv::Mat background_, compensated_, raw_, held_, since_, released_, composite_, scratch_, dilate_kernel_;
  cv::Mat labels_, frame_edges_, background_edges_;
  cv::Mat input_;  // the frame classify() classified: the caller's or compensated_
  std::vector<float> gain_samples_;
};

}  // namespace pomnet::edge_camera
