#include "pomnet/edge_camera/runner.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <deque>

#include "test_util.hpp"

namespace pomnet::edge_camera {
namespace {

// An in-memory source playing a script of read results; open() succeeds
// or fails as scripted and records when it was called.
class ScriptedSource final : public FrameSource {
 public:
  ScriptedSource(Clock& clock, bool live, std::deque<ReadStatus> script, std::deque<bool> opens = {})
      : clock_(clock), live_(live), script_(std::move(script)), opens_(std::move(opens)) {}
  Status open() override {
    open_times.push_back(clock_.now_ns());
    if (stop_after_opens > 0 && open_times.size() >= stop_after_opens) stop->store(true);
    bool ok = true;
    if (!opens_.empty()) {
      ok = opens_.front();
      opens_.pop_front();
    }
    return ok ? Status::ok_status() : Status::error("scripted open failure");
  }
  void close() override { ++closes; }
  ReadStatus read(Frame& f) override {
    if (script_.empty()) return live_ ? ReadStatus::kLost : ReadStatus::kEnd;
    ReadStatus s = script_.front();
    script_.pop_front();
    f.index = index_++;
    f.capture_time_ns = live_ ? clock_.now_ns() : static_cast<TimeNs>(f.index) * 40 * kNsPerMs;
    f.image = scene_.frame(f.index % 2 ? cv::Rect(10, 10, 20, 30) : cv::Rect(30, 10, 20, 30),
                           static_cast<int>(f.index));
    if (s == ReadStatus::kFrame && f.index == wrong_size_at) f.image = cv::Mat(10, 10, CV_8UC3);
    if (f.index >= gain_from) f.image.convertTo(f.image, CV_8UC3, 1.6);
    if (live_) clock_.sleep_until(clock_.now_ns() + 40 * kNsPerMs);
    return s;
  }
  bool live() const override { return live_; }
  double fps() const override { return 25; }
  std::string describe() const override { return "scripted"; }

  std::vector<TimeNs> open_times;
  int closes = 0;
  std::uint64_t wrong_size_at = 1000;
  std::uint64_t gain_from = 1000;  // frames from this index on are 1.6 times brighter
  std::size_t stop_after_opens = 0;  // sets *stop at that open
  std::atomic<bool>* stop = nullptr;

 private:
  Clock& clock_;
  bool live_;
  std::deque<ReadStatus> script_;
  std::deque<bool> opens_;
  std::uint64_t index_ = 0;
  testing::Scene scene_{64, 48};
};

class CollectSink final : public FrameSink {
 public:
  bool publish(const SilhouetteFrame& f) override {
    frames.push_back(f.frame_number);
    times.push_back(f.capture_time_ns);
    EXPECT_EQ(f.width, 32);
    EXPECT_EQ(f.height, 24);
    EXPECT_FALSE(f.mask.empty());
    return ok;
  }
  void flush() override { ++flushes; }
  std::vector<std::uint64_t> frames;
  std::vector<TimeNs> times;
  int flushes = 0;
  bool ok = true;
};

Pipeline make_pipeline(int warmup) {
  PipelineOptions o;
  o.warmup_frames = warmup;
  auto p = Pipeline::create(testing::camera(64, 48, 32, 24), o);
  if (!p) throw std::runtime_error(p.error());
  return std::move(p).value();
}

std::deque<ReadStatus> frames(int n) { return std::deque<ReadStatus>(static_cast<std::size_t>(n), ReadStatus::kFrame); }

TEST(Runner, FileEndsAfterFlushWithEverythingCounted) {
  ManualClock clock(kNsPerSecond);
  auto script = frames(10);
  script[4] = ReadStatus::kCorrupt;
  ScriptedSource source(clock, false, script);
  source.wrong_size_at = 6;
  Pipeline pipeline = make_pipeline(3);
  CollectSink sink;
  RunStats stats(clock);
  RunnerOptions o;
  o.rate = 0;
  Runner runner(source, pipeline, {&sink}, clock, stats, o);
  std::atomic<bool> stop{false};
  EXPECT_EQ(runner.run(stop), RunOutcome::kSourceEnded);
  EXPECT_EQ(sink.flushes, 1);
  // 10 in: 0..2 warm-up, 4 corrupt, 6 wrong size; 3, 5, 7, 8, 9 published.
  EXPECT_EQ(sink.frames, (std::vector<std::uint64_t>{3, 5, 7, 8, 9}));
  const StatsSnapshot s = stats.snapshot(false);
  EXPECT_EQ(s.frames_in, 10u);
  EXPECT_EQ(s.warmup, 3u);
  EXPECT_EQ(s.published, 5u);
  EXPECT_EQ(s.dropped.at(std::string(kDropCorrupt)), 1u);
  EXPECT_EQ(s.dropped.at(std::string(kDropWrongSize)), 1u);
  EXPECT_EQ(s.state, SourceState::kEnded);
  EXPECT_EQ(clock.now_ns(), kNsPerSecond);  // rate 0: no pacing
}

TEST(Runner, PacesFilesAtRateTimesFps) {
  ManualClock clock(0);
  ScriptedSource source(clock, false, frames(11));
  Pipeline pipeline = make_pipeline(0);
  CollectSink sink;
  RunStats stats(clock);
  RunnerOptions o;
  o.rate = 2;  // 25 fps * 2: 20 ms per frame
  Runner runner(source, pipeline, {&sink}, clock, stats, o);
  std::atomic<bool> stop{false};
  EXPECT_EQ(runner.run(stop), RunOutcome::kSourceEnded);
  EXPECT_EQ(clock.now_ns(), 10 * 20 * kNsPerMs);
}

TEST(Runner, OnceStopsAfterNFrames) {
  ManualClock clock;
  ScriptedSource source(clock, false, frames(50));
  Pipeline pipeline = make_pipeline(2);
  CollectSink sink;
  RunStats stats(clock);
  RunnerOptions o;
  o.max_frames = 7;
  o.rate = 0;
  Runner runner(source, pipeline, {&sink}, clock, stats, o);
  std::atomic<bool> stop{false};
  EXPECT_EQ(runner.run(stop), RunOutcome::kFrameLimit);
  EXPECT_EQ(stats.snapshot(false).frames_in, 7u);
  EXPECT_EQ(sink.frames.size(), 5u);
  EXPECT_EQ(sink.flushes, 1);
}

TEST(Runner, LostLiveSourceReconnectsWithBackoff) {
  ManualClock clock(0);
  auto script = frames(3);
  script.push_back(ReadStatus::kLost);
  for (int i = 0; i < 3; ++i) script.push_back(ReadStatus::kFrame);
  // After the loss: three failed opens, then one that works.
  ScriptedSource source(clock, true, script, {false, false, false, true});
  Pipeline pipeline = make_pipeline(1);
  CollectSink sink;
  RunStats stats(clock);
  RunnerOptions o;
  o.max_frames = 6;
  o.reconnect_initial_ns = 500 * kNsPerMs;
  o.reconnect_max_ns = 1500 * kNsPerMs;
  Runner runner(source, pipeline, {&sink}, clock, stats, o);
  std::atomic<bool> stop{false};
  EXPECT_EQ(runner.run(stop), RunOutcome::kFrameLimit);
  ASSERT_EQ(source.open_times.size(), 4u);
  // Lost at 160 ms (three frames and the failed read, 40 ms each); then
  // waits 0.5, 1, 1.5 (the cap), 1.5 s.
  const TimeNs lost = 4 * 40 * kNsPerMs;
  EXPECT_EQ(source.open_times[0], lost + 500 * kNsPerMs);
  EXPECT_EQ(source.open_times[1], lost + 1500 * kNsPerMs);
  EXPECT_EQ(source.open_times[2], lost + 3000 * kNsPerMs);
  EXPECT_EQ(source.open_times[3], lost + 4500 * kNsPerMs);
  EXPECT_EQ(source.closes, 1);
  const StatsSnapshot s = stats.snapshot(true);
  EXPECT_EQ(s.source_lost, 1u);
  EXPECT_EQ(s.reconnects, 1u);
  EXPECT_EQ(s.frames_in, 6u);
  ASSERT_FALSE(s.errors.empty());
  EXPECT_EQ(s.errors.back(), "scripted open failure");
  // Capture times of live frames are the clock at grab: increasing.
  for (std::size_t i = 1; i < sink.times.size(); ++i) EXPECT_GT(sink.times[i], sink.times[i - 1]);
}

TEST(Runner, StopFlagEndsReconnectWaits) {
  ManualClock clock(0);
  ScriptedSource source(clock, true, {ReadStatus::kLost}, {false, false, false, false, false, false});
  Pipeline pipeline = make_pipeline(1);
  CollectSink sink;
  RunStats stats(clock);
  std::atomic<bool> stop{false};
  source.stop = &stop;
  source.stop_after_opens = 2;  // a "signal" during the second attempt
  Runner runner(source, pipeline, {&sink}, clock, stats, {});
  EXPECT_EQ(runner.run(stop), RunOutcome::kStopped);
  EXPECT_EQ(source.open_times.size(), 2u);
  EXPECT_EQ(sink.flushes, 1);
  EXPECT_EQ(stats.snapshot(true).state, SourceState::kStopped);
}

TEST(Runner, LightingChangeIsCountedAndItsSecondNotPublished) {
  ManualClock clock;
  ScriptedSource source(clock, false, frames(60));
  source.gain_from = 20;  // frame 20 at 0.8 s: lights on
  Pipeline pipeline = make_pipeline(3);
  CollectSink sink;
  RunStats stats(clock);
  RunnerOptions o;
  o.rate = 0;
  Runner runner(source, pipeline, {&sink}, clock, stats, o);
  std::atomic<bool> stop{false};
  EXPECT_EQ(runner.run(stop), RunOutcome::kSourceEnded);
  const StatsSnapshot s = stats.snapshot(false);
  EXPECT_EQ(s.lighting_changes, 1u);
  // Frame 20 and the relearn second after it (to 1.8 s: frame 45).
  EXPECT_EQ(s.dropped.at(std::string(kDropLightingChange)), 26u);
  EXPECT_EQ(s.warmup, 3u);
  EXPECT_EQ(s.published, 60u - 3u - 26u);
  ASSERT_FALSE(sink.frames.empty());
  EXPECT_EQ(std::count(sink.frames.begin(), sink.frames.end(), 20u), 0);
  EXPECT_EQ(std::count(sink.frames.begin(), sink.frames.end(), 46u), 1);
}

TEST(Runner, FailedPublishIsCountedNotFatal) {
  ManualClock clock;
  ScriptedSource source(clock, false, frames(5));
  Pipeline pipeline = make_pipeline(1);
  CollectSink sink;
  sink.ok = false;
  RunStats stats(clock);
  RunnerOptions o;
  o.rate = 0;
  Runner runner(source, pipeline, {&sink}, clock, stats, o);
  std::atomic<bool> stop{false};
  EXPECT_EQ(runner.run(stop), RunOutcome::kSourceEnded);
  const StatsSnapshot s = stats.snapshot(false);
  EXPECT_EQ(s.published, 0u);
  EXPECT_EQ(s.dropped.at(std::string(kDropPublishFailed)), 4u);
}

}  // namespace
}  // namespace pomnet::edge_camera
