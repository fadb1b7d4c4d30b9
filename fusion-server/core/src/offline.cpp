#include "pomnet/fusion/offline.hpp"

#include <cstdio>
#include <fstream>
#include <map>
#include <opencv2/imgcodecs.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "pomnet/edge_uwb/core.hpp"
#include "pomnet/geometry/view_mapper.hpp"
#include "pomnet/metrics/csv.hpp"
#include "pomnet/rle.hpp"

namespace pomnet::fusion {
namespace {

struct FrameTime {
  std::int64_t frame = 0;
  TimeNs time_ns = 0;
};

Result<std::vector<FrameTime>> read_frame_times(const std::filesystem::path& path) {
  std::ifstream in(path);
  if (!in) return Status::error(path.string() + ": cannot open");
  std::vector<FrameTime> frames;
  std::string line;
  int line_number = 0;
  while (std::getline(in, line)) {
    ++line_number;
    if (line_number == 1) {
      if (line != "frame,time_ns")
        return Status::error(path.string() + ":1: expected the header 'frame,time_ns'");
      continue;
    }
    if (line.empty() || line[0] == '#') continue;
    FrameTime f;
    char comma = 0;
    std::istringstream fields(line);
    if (!(fields >> f.frame >> comma >> f.time_ns) || comma != ',' || !(fields >> std::ws).eof())
      return Status::error(path.string() + ":" + std::to_string(line_number) +
                           ": expected 'frame,time_ns', got '" + line + "'");
    if (!frames.empty() && f.time_ns < frames.back().time_ns)
      return Status::error(path.string() + ":" + std::to_string(line_number) +
                           ": frame times must not go back");
    frames.push_back(f);
  }
  return frames;
}

std::string mask_name(std::int64_t frame) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%06lld.png", static_cast<long long>(frame));
  return buf;
}

// One row per detection of each set (frame: the set's frame number when its
// time is a frame's, else -1), and the totals.
void write_estimates(const std::vector<SetResult>& results, const std::map<TimeNs, std::int64_t>& frame_of_time,
                     std::ostream& estimates, std::ostream* tracks, OfflineSummary& summary) {
  for (const auto& r : results) {
    ++summary.sets;
    summary.total_iterations += static_cast<std::uint64_t>(r.iterations);
    const auto it = frame_of_time.find(r.set_time_ns);
    if (tracks) {
      for (const auto& t : r.tracks) {
        metrics::TrackPoint row;
        row.frame = it == frame_of_time.end() ? -1 : it->second;
        row.time_ns = r.set_time_ns;
        row.track = std::to_string(t.track.id);
        row.pos = {t.track.x, t.track.y};
        row.tag = t.track.tag;
        row.state = t.track.state == track::TrackState::tentative   ? metrics::TrackPointState::Tentative
                    : t.track.state == track::TrackState::confirmed ? metrics::TrackPointState::Confirmed
                                                                    : metrics::TrackPointState::Lost;
        metrics::write_track_row(*tracks, row);
        ++summary.track_rows;
      }
    }
    for (const auto& d : r.detections) {
      metrics::Detection row;
      row.frame = it == frame_of_time.end() ? -1 : it->second;
      row.time_ns = r.set_time_ns;
      row.pos = {d.detection.position.x, d.detection.position.y};
      row.p = d.detection.peak_probability;
      row.tag = d.tag;
      metrics::write_detection_row(estimates, row);
      ++summary.detections;
      if (!d.tag.empty()) ++summary.tagged_detections;
    }
  }
}

}  // namespace

Result<OfflineSummary> run_offline(RoomFusion& fusion, const OfflineInput& input,
                                   std::ostream& estimates, std::ostream* tracks) {
  auto frames = read_frame_times(input.frame_times);
  if (!frames) return frames.status();

  std::vector<metrics::UwbSample> uwb;
  if (!input.uwb_log.empty()) {
    auto log = metrics::read_uwb_file(input.uwb_log.string());
    if (!log) return log.status();
    uwb = std::move(log).value();
    std::stable_sort(uwb.begin(), uwb.end(),
                     [](const auto& a, const auto& b) { return a.time_ns < b.time_ns; });
  }
  auto room_frame = edge_uwb::RoomFrame::from_room(fusion.room());
  if (!room_frame) return room_frame.status();

  auto cameras = geometry::cameras_from_config(fusion.room());
  if (!cameras) return cameras.status();
  std::vector<geometry::ViewMapper> mappers;
  for (const auto& c : *cameras) mappers.emplace_back(c);

  OfflineSummary summary;
  std::map<TimeNs, std::int64_t> frame_of_time;
  auto write = [&](const std::vector<SetResult>& results) {
    write_estimates(results, frame_of_time, estimates, tracks, summary);
  };

  estimates << metrics::kDetectionsHeader << '\n';
  if (tracks) *tracks << metrics::kTracksHeader << '\n';
  std::size_t next_uwb = 0;
  for (const auto& f : *frames) {
    for (; next_uwb < uwb.size() && uwb[next_uwb].time_ns <= f.time_ns; ++next_uwb) {
      const auto& s = uwb[next_uwb];
      const auto p = room_frame->to_room(s.x, s.y, s.z);
      fusion.add_uwb({s.tag, {}, s.time_ns, p[0], p[1], p[2], s.sigma * room_frame->scale()});
      ++summary.uwb_readings;
    }
    frame_of_time[f.time_ns] = f.frame;
    for (std::size_t c = 0; c < fusion.cameras().size(); ++c) {
      const auto& camera = fusion.cameras()[c];
      const auto dir = input.masks_dir / camera;
      // (Looked for before reading: OpenCV warns on stderr of every file it
      // cannot open, and a camera's warm-up frames have none.)
      auto path = dir / mask_name(f.frame);
      if (!std::filesystem::exists(path)) path = dir / ("mask_" + mask_name(f.frame));
      if (!std::filesystem::exists(path)) {
        ++summary.missing_masks;
        continue;
      }
      cv::Mat mask = cv::imread(path.string(), cv::IMREAD_GRAYSCALE);
      if (mask.empty()) return Status::error(path.string() + ": not an image OpenCV can read");
      const geometry::ViewMapper& mapper = mappers[c];
      if (mask.size() == mapper.image_size() && mask.size() != mapper.view_size() && !input.image_masks_undistorted) {
        mask = mapper.mask_to_view(mask);
      } else if (mask.size() != mapper.view_size() && mask.size() != mapper.image_size()) {
        return Status::error(path.string() + ": " + std::to_string(mask.cols) + "x" + std::to_string(mask.rows) +
                             " mask fits neither camera '" + camera + "''s " +
                             std::to_string(mapper.view_size().width) + "x" +
                             std::to_string(mapper.view_size().height) + " view nor its " +
                             std::to_string(mapper.image_size().width) + "x" +
                             std::to_string(mapper.image_size().height) + " image");
      }
      const auto bytes = rle::encode_mask(mask.data, mask.cols, mask.rows, static_cast<std::ptrdiff_t>(mask.step));
      SilhouetteIn s;
      s.camera = camera;
      s.capture_ns = f.time_ns;
      s.frame_number = static_cast<std::uint64_t>(f.frame);
      s.width = mask.cols;
      s.height = mask.rows;
      s.mask = bytes;
      fusion.add_silhouette(s, f.time_ns);
    }
    ++summary.frames;
    write(fusion.poll(f.time_ns));
  }
  write(fusion.flush());
  if (!estimates) return Status::error("cannot write the estimates");
  if (tracks && !*tracks) return Status::error("cannot write the tracks");
  return summary;
}

Result<OfflineSummary> run_offline_recorded(RoomFusion& fusion, const RecordedSource& source,
                                            std::ostream& estimates, std::ostream* tracks) {
  OfflineSummary summary;
  std::map<TimeNs, std::int64_t> frame_of_time;  // capture time -> frame number, recent ones
  auto write = [&](const std::vector<SetResult>& results) {
    write_estimates(results, frame_of_time, estimates, tracks, summary);
  };
  estimates << metrics::kDetectionsHeader << '\n';
  if (tracks) *tracks << metrics::kTracksHeader << '\n';
  RecordedInput in;
  std::uint64_t last_frame = UINT64_MAX;
  while (true) {
    in.silhouette.reset();
    in.uwb.reset();
    auto more = source(in);
    if (!more) return more.status();
    if (!*more) break;
    if (in.silhouette) {
      auto& s = *in.silhouette;
      s.mask = std::span<const std::uint8_t>(in.mask_bytes.data(), in.mask_bytes.size());
      frame_of_time[s.capture_ns] = static_cast<std::int64_t>(s.frame_number);
      while (frame_of_time.size() > 4096) frame_of_time.erase(frame_of_time.begin());
      if (s.frame_number != last_frame) {
        ++summary.frames;
        last_frame = s.frame_number;
      }
      fusion.add_silhouette(s, in.arrival_ns);
    }
    if (in.uwb) {
      fusion.add_uwb(*in.uwb);
      ++summary.uwb_readings;
    }
    write(fusion.poll(in.arrival_ns));
  }
  write(fusion.flush());
  if (!estimates) return Status::error("cannot write the estimates");
  if (tracks && !*tracks) return Status::error("cannot write the tracks");
  return summary;
}

}  // namespace pomnet::fusion
