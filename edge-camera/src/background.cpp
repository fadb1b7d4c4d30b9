#include "pomnet/edge_camera/background.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <vector>

#include <opencv2/imgproc.hpp>
#include <opencv2/video.hpp>

namespace pomnet::edge_camera {
namespace {

// Gain estimate: every kGainStep-th pixel in both directions.
constexpr int kGainStep = 4;
constexpr int kGainMinSamples = 50;
constexpr int kSaturated = 250;   // a channel this bright may be clipped
constexpr int kDarkSum = 30;      // b + g + r below this: too dark to compare
// Soft-shadow chromaticity test: the tolerance grows by this many grey
// levels over the pixel's b + g + r (sensor noise on dark pixels).
constexpr double kChromaNoise = 4.0;
// Ghost test: every kGhostEvery frames, on blobs with pixels held for at
// least kGhostAge seconds; a ghost's outline has kGhostEdgeRatio times more
// edge in the background image than in the frame.
constexpr std::uint64_t kGhostEvery = 5;
// The background image is read from the model every kBackgroundEvery frames
// while running (about 0.9 ms of a model pass at 320x240 each time).
constexpr std::uint64_t kBackgroundEvery = 4;
// The selective update (a second model pass) runs every kUpdateEvery frames.
constexpr std::uint64_t kUpdateEvery = 2;
constexpr double kGhostAge = 1.0;
constexpr double kGhostEdgeRatio = 1.5;
constexpr int kGhostMinOutline = 12;  // outline pixels

// |d/dx| + |d/dy| (Sobel 3x3) summed over the three colour channels, CV_16S
// (colour: a person's outline may have little contrast in grey).
void edges(const cv::Mat& bgr, cv::Mat& dx, cv::Mat& dy, cv::Mat& out) {
  cv::Sobel(bgr, dx, CV_16S, 1, 0, 3);
  cv::Sobel(bgr, dy, CV_16S, 0, 1, 3);
  cv::Mat sum = cv::abs(dx) + cv::abs(dy);
  cv::transform(sum, out, cv::Matx13f(1, 1, 1));
}

}  // namespace

BackgroundModel::BackgroundModel(cv::Size size, const PipelineOptions& options) : options_(options), size_(size) {
  const double threshold = options.threshold;
  const bool shadows = options.shadow_ratio_min > 0;
  if (options.subtractor == Subtractor::kMog2) {
    auto m = cv::createBackgroundSubtractorMOG2(options.history, threshold > 0 ? threshold : 16.0, shadows);
    m->setShadowValue(127);
    if (shadows) m->setShadowThreshold(options.shadow_ratio_min);
    subtractor_ = m;
  } else {
    auto k = cv::createBackgroundSubtractorKNN(options.history, threshold > 0 ? threshold : 400.0, shadows);
    k->setShadowValue(127);
    if (shadows) k->setShadowThreshold(options.shadow_ratio_min);
    subtractor_ = k;
  }
  dilate_kernel_ = cv::getStructuringElement(cv::MORPH_RECT, cv::Size(3, 3));
  phase_ = options.warmup_frames > 0 ? BackgroundPhase::kWarmup : BackgroundPhase::kRunning;
}

bool BackgroundModel::selective_update() const {
  return options_.still_seconds > 0 && options_.subtractor == Subtractor::kMog2;
}

double BackgroundModel::running_rate() const {
  return options_.learning_rate >= 0 ? options_.learning_rate : 1.0 / options_.history;
}

double BackgroundModel::estimate_gain(const cv::Mat& frame) {
  // The median of per-sample ratios: people not yet known as foreground
  // (just come in) are outliers, not a bias.
  const bool have_held = held_.size() == frame.size();
  gain_samples_.clear();
  for (int y = kGainStep / 2; y < frame.rows; y += kGainStep) {
    const auto* f = frame.ptr<std::uint8_t>(y);
    const auto* b = background_.ptr<std::uint8_t>(y);
    const auto* h = have_held ? held_.ptr<std::uint8_t>(y) : nullptr;
    for (int x = kGainStep / 2; x < frame.cols; x += kGainStep) {
      if (h != nullptr && h[x] != 0) continue;
      const std::uint8_t* F = f + 3 * x;
      const std::uint8_t* B = b + 3 * x;
      if (std::max({F[0], F[1], F[2]}) >= kSaturated || std::max({B[0], B[1], B[2]}) >= kSaturated) continue;
      const int sb = B[0] + B[1] + B[2];
      if (sb < kDarkSum) continue;
      gain_samples_.push_back(static_cast<float>(F[0] + F[1] + F[2]) / static_cast<float>(sb));
    }
  }
  if (gain_samples_.size() < static_cast<std::size_t>(kGainMinSamples)) return 1.0;
  const auto mid = gain_samples_.begin() + static_cast<std::ptrdiff_t>(gain_samples_.size() / 2);
  std::nth_element(gain_samples_.begin(), mid, gain_samples_.end());
  return *mid;
}

int BackgroundModel::drop_soft_shadows(const cv::Mat& frame, cv::Mat& mask) const {
  const double lo = options_.shadow_ratio_min, hi = options_.shadow_ratio_max;
  int dropped = 0;
  for (int y = 0; y < mask.rows; ++y) {
    auto* m = mask.ptr<std::uint8_t>(y);
    const auto* f = frame.ptr<std::uint8_t>(y);
    const auto* b = background_.ptr<std::uint8_t>(y);
    for (int x = 0; x < mask.cols; ++x) {
      if (m[x] == 0) continue;
      const std::uint8_t* I = f + 3 * x;
      const std::uint8_t* B = b + 3 * x;
      const int sb = B[0] + B[1] + B[2];
      const int si = I[0] + I[1] + I[2];
      if (sb < kDarkSum || si == 0) continue;
      const double bb = B[0] * B[0] + B[1] * B[1] + B[2] * B[2];
      const double ratio = (I[0] * B[0] + I[1] * B[1] + I[2] * B[2]) / bb;
      if (ratio < lo || ratio > hi) continue;
      double chroma = 0;
      for (int c = 0; c < 3; ++c) {
        chroma = std::max(chroma, std::abs(static_cast<double>(I[c]) / si - static_cast<double>(B[c]) / sb));
      }
      if (chroma <= options_.shadow_chroma + kChromaNoise / si) {
        m[x] = 0;
        ++dropped;
      }
    }
  }
  return dropped;
}

int BackgroundModel::release_ghosts(const cv::Mat& foreground, float t) {
  cv::compare(since_, cv::Scalar(t - static_cast<float>(kGhostAge)), scratch_, cv::CMP_LT);
  cv::bitwise_and(scratch_, foreground, scratch_);
  if (cv::countNonZero(scratch_) == 0) return 0;
  const int n = cv::connectedComponents(foreground, labels_, 8, CV_32S);
  if (n <= 1) return 0;
  cv::Mat dx, dy;
  edges(input_, dx, dy, frame_edges_);
  edges(background_, dx, dy, background_edges_);
  // The outline: two pixels wide, across the blob's edge; outer pixels take
  // the label of the blob next to them.
  cv::Mat outer, inner;
  cv::dilate(foreground, outer, dilate_kernel_);
  cv::erode(foreground, inner, dilate_kernel_);
  // The label of a pixel, or of a blob beside it.
  auto label_near = [&](int y, int x) {
    for (int v = std::max(0, y - 1); v <= std::min(foreground.rows - 1, y + 1); ++v) {
      const int* l = labels_.ptr<int>(v);
      for (int u = std::max(0, x - 1); u <= std::min(foreground.cols - 1, x + 1); ++u) {
        if (l[u] > 0) return l[u];
      }
    }
    return 0;
  };
  std::vector<double> edge_frame(static_cast<std::size_t>(n), 0), edge_background(static_cast<std::size_t>(n), 0);
  std::vector<int> outline(static_cast<std::size_t>(n), 0);
  std::vector<std::uint8_t> old(static_cast<std::size_t>(n), 0);
  for (int y = 0; y < foreground.rows; ++y) {
    const auto* o = outer.ptr<std::uint8_t>(y);
    const auto* i = inner.ptr<std::uint8_t>(y);
    const auto* a = scratch_.ptr<std::uint8_t>(y);
    const int* l = labels_.ptr<int>(y);
    const auto* ef = frame_edges_.ptr<std::int16_t>(y);
    const auto* eb = background_edges_.ptr<std::int16_t>(y);
    for (int x = 0; x < foreground.cols; ++x) {
      if (a[x] != 0) old[static_cast<std::size_t>(l[x])] = 1;
      if (o[x] == 0 || i[x] != 0) continue;
      const auto k = static_cast<std::size_t>(l[x] > 0 ? l[x] : label_near(y, x));
      if (k == 0) continue;
      edge_frame[k] += ef[x];
      edge_background[k] += eb[x];
      ++outline[k];
    }
  }
  std::vector<std::uint8_t> ghost(static_cast<std::size_t>(n), 0);
  int ghosts = 0;
  for (std::size_t k = 1; k < ghost.size(); ++k) {
    if (old[k] && outline[k] >= kGhostMinOutline && edge_background[k] > kGhostEdgeRatio * edge_frame[k]) {
      ghost[k] = 1;
      ++ghosts;
    }
  }
  if (ghosts == 0) return 0;
  // A ghost is learned from now on: "foreground since forever".
  for (int y = 0; y < foreground.rows; ++y) {
    const int* l = labels_.ptr<int>(y);
    float* s = since_.ptr<float>(y);
    for (int x = 0; x < foreground.cols; ++x) {
      if (ghost[static_cast<std::size_t>(l[x])]) s[x] = -1e30f;
    }
  }
  return ghosts;
}

void BackgroundModel::restart(const cv::Mat& frame, double t_s) {
  subtractor_->apply(frame, raw_, 1.0);  // a rate >= 1 re-initialises the model from this frame
  input_ = frame;
  phase_ = BackgroundPhase::kRelearn;
  relearn_until_s_ = t_s + options_.relearn_seconds;
  ++lighting_changes_;
  held_.release();
  since_.release();
}

Classification BackgroundModel::classify(const cv::Mat& frame, double t_s, cv::Mat& mask) {
  CV_Assert(frame.type() == CV_8UC3 && frame.size() == size_);
  if (origin_s_ < 0) origin_s_ = t_s;
  ++frames_;
  Classification c;
  const bool have_model = frames_ > 1;
  const bool selective = selective_update();
  const bool soft_shadows = options_.shadow_ratio_min > 0 && options_.shadow_ratio_max > 0;
  const bool need_background =
      have_model && (options_.gain_compensation || options_.lighting_gain > 0 || selective || soft_shadows);
  // The background image moves at the learning rate: while running it is
  // refreshed every kBackgroundEvery frames (it costs a model pass).
  if (need_background && (phase_ != BackgroundPhase::kRunning || background_.empty() ||
                          frames_ % kBackgroundEvery == 0)) {
    subtractor_->getBackgroundImage(background_);
  }
  // Step 1: the gain, and the frame divided by it.
  input_ = frame;
  if (need_background) {
    c.gain = estimate_gain(frame);
    if (options_.gain_compensation && std::abs(c.gain - 1.0) > 0.002) {
      frame.convertTo(compensated_, CV_8UC3, 1.0 / c.gain);
      input_ = compensated_;
    }
  }

  if (phase_ != BackgroundPhase::kRunning || !have_model) {
    // Warm-up and relearn: learn the frame, with OpenCV's fast schedule
    // unless a rate is set.
    subtractor_->apply(input_, raw_, options_.learning_rate);
    c.phase = phase_;
    if (phase_ == BackgroundPhase::kWarmup && frames_ >= static_cast<std::uint64_t>(options_.warmup_frames)) {
      phase_ = BackgroundPhase::kRunning;
    } else if (phase_ == BackgroundPhase::kRelearn && t_s >= relearn_until_s_) {
      phase_ = BackgroundPhase::kRunning;
    } else if (phase_ == BackgroundPhase::kRunning) {
      // No model yet (warm-up 0): the first frame is learned, nothing is foreground.
      mask = cv::Mat::zeros(size_, CV_8UC1);
      learned_ = true;
    }
    return c;
  }

  // Step 4 (gain): a jump of brightness the compensation should not hide.
  const double g = options_.lighting_gain;
  if (g > 0 && (c.gain > 1.0 + g || c.gain < 1.0 / (1.0 + g))) {
    restart(frame, t_s);
    c.phase = BackgroundPhase::kRelearn;
    c.lighting_change = true;
    return c;
  }
  // Step 2: classify; without selective update this is also the update.
  const double rate = selective ? 0.0 : running_rate();
  subtractor_->apply(input_, raw_, rate);
  learned_ = !selective;
  cv::threshold(raw_, mask, 200, 255, cv::THRESH_BINARY);  // shadows are 127
  // Step 3.
  if (soft_shadows) c.soft_shadow_pixels = drop_soft_shadows(input_, mask);
  // Step 4 (share).
  c.share = static_cast<double>(cv::countNonZero(mask)) / static_cast<double>(size_.area());
  if (options_.lighting_share > 0 && c.share > options_.lighting_share) {
    restart(frame, t_s);
    c.phase = BackgroundPhase::kRelearn;
    c.lighting_change = true;
    return c;
  }
  c.phase = BackgroundPhase::kRunning;
  return c;
}

void BackgroundModel::update(const cv::Mat& foreground, double t_s) {
  CV_Assert(foreground.type() == CV_8UC1 && foreground.size() == size_);
  cv::dilate(foreground, held_, dilate_kernel_);
  if (learned_) {
    learned_ = false;
    return;
  }
  // Pixels foreground without a break since `since_` (seconds after the
  // origin); those older than still_seconds are learned again.
  const float t = static_cast<float>(t_s - origin_s_);
  if (since_.size() != size_) since_ = cv::Mat(size_, CV_32FC1, cv::Scalar(t));
  cv::bitwise_not(foreground, scratch_);
  since_.setTo(cv::Scalar(t), scratch_);
  // Ghosts (where something that was learned has gone) are learned at once.
  if (++updates_ % kGhostEvery == 0) ghosts_ += static_cast<std::uint64_t>(release_ghosts(foreground, t));
  cv::compare(since_, cv::Scalar(t - static_cast<float>(options_.still_seconds)), released_, cv::CMP_LT);
  held_.setTo(cv::Scalar(0), released_);
  // The frame where nothing is held, the background image where it is;
  // learned every kUpdateEvery frames at kUpdateEvery times the rate.
  if (updates_ % kUpdateEvery != 0) return;
  input_.copyTo(composite_);
  background_.copyTo(composite_, held_);
  subtractor_->apply(composite_, scratch_, std::min(1.0, running_rate() * static_cast<double>(kUpdateEvery)));
}

}  // namespace pomnet::edge_camera
