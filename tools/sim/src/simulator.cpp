#include "pomnet/sim/simulator.hpp"

#include <netdb.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <fstream>
#include <opencv2/core/utility.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/videoio.hpp>
#include <thread>

#include "pomnet/metrics/csv.hpp"
#include "pomnet/sim/lighting.hpp"

namespace pomnet::sim {
namespace {

std::uint64_t mix(std::uint64_t a, std::uint64_t b, std::uint64_t c) {
  std::uint64_t z = a * 0x9E3779B97F4A7C15ULL ^ (b + 0x632BE59BD9B4E019ULL) * 0xC2B2AE3D27D4EB4FULL ^ c;
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
  return z ^ (z >> 31);
}

std::string frame_name(int frame) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%06d.png", frame);
  return buf;
}

// A UDP socket connected to host:port.
class UdpSender {
 public:
  ~UdpSender() {
    if (fd_ >= 0) ::close(fd_);
  }
  Status open(const std::string& dest) {
    const auto colon = dest.rfind(':');
    if (colon == std::string::npos || colon == 0 || colon + 1 == dest.size()) {
      return Status::error("--uwb-udp: expected HOST:PORT, got '" + dest + "'");
    }
    const std::string host = dest.substr(0, colon), port = dest.substr(colon + 1);
    addrinfo hints{};
    hints.ai_family = AF_UNSPEC;
    hints.ai_socktype = SOCK_DGRAM;
    addrinfo* res = nullptr;
    if (int rc = ::getaddrinfo(host.c_str(), port.c_str(), &hints, &res); rc != 0) {
      return Status::error("--uwb-udp: cannot resolve '" + dest + "': " + gai_strerror(rc));
    }
    for (addrinfo* a = res; a != nullptr; a = a->ai_next) {
      fd_ = ::socket(a->ai_family, a->ai_socktype, a->ai_protocol);
      if (fd_ < 0) continue;
      if (::connect(fd_, a->ai_addr, a->ai_addrlen) == 0) break;
      ::close(fd_);
      fd_ = -1;
    }
    ::freeaddrinfo(res);
    if (fd_ < 0) return Status::error("--uwb-udp: cannot open a UDP socket to '" + dest + "'");
    return Status::ok_status();
  }
  bool send(const std::array<std::uint8_t, 40>& packet) {
    return ::send(fd_, packet.data(), packet.size(), 0) == static_cast<ssize_t>(packet.size());
  }

 private:
  int fd_ = -1;
};

}  // namespace

Simulator::Simulator(Scene scene) : scene_(std::move(scene)) {
  renderers_.resize(scene_.cameras.size());
  cv::parallel_for_(cv::Range(0, static_cast<int>(scene_.cameras.size())), [&](const cv::Range& r) {
    for (int c = r.start; c < r.end; ++c) renderers_[c] = std::make_unique<CameraRenderer>(scene_, c);
  });
  uwb_ = simulate_uwb(scene_);
  exposure_.resize(renderers_.size());
  const int frames = scene_.frame_count();
  for (std::size_t c = 0; c < renderers_.size(); ++c) {
    const ExposureSettings* ae = scene_.exposure_of(scene_.cameras[c].id());
    if (ae == nullptr) continue;
    // The mean the camera would see at gain 1, frame by frame.
    std::vector<double> mean(static_cast<std::size_t>(std::max(frames, 1)));
    for (std::size_t f = 0; f < mean.size(); ++f) {
      const double t = ns_to_seconds(scene_.frame_time(static_cast<int>(f)) - scene_.start_time_ns);
      const LightLevels levels = light_levels(scene_, t);
      mean[f] =
          renderers_[c]->mean_grey(levels.lamps) * lighting_gain(scene_, c, t) * levels.global;
    }
    const double target = ae->target_mean.value_or(renderers_[c]->mean_grey());
    exposure_[c] = exposure_gains(*ae, mean, target, 1.0 / scene_.fps());
  }
}

double Simulator::exposure_gain(int frame, std::size_t camera) const {
  const auto& g = exposure_.at(camera);
  if (g.empty()) return 1.0;
  return g[static_cast<std::size_t>(std::clamp(frame, 0, static_cast<int>(g.size()) - 1))];
}

FrameLighting Simulator::lighting(int frame, std::size_t camera) const {
  const double t = ns_to_seconds(scene_.frame_time(frame) - scene_.start_time_ns);
  FrameLighting out;
  if (scene_.light_changes.empty()) {
    out.gain = lighting_gain(scene_, camera, t) * exposure_gain(frame, camera);
    return out;
  }
  LightLevels levels = light_levels(scene_, t);
  out.gain = lighting_gain(scene_, camera, t) * levels.global * exposure_gain(frame, camera);
  if (!levels.lamps_as_at_start) out.lamp_levels = std::move(levels.lamps);
  return out;
}

metrics::TruthFrame Simulator::truth(int frame) const {
  metrics::TruthFrame f;
  f.frame = frame;
  f.time_ns = scene_.frame_time(frame);
  const double t = ns_to_seconds(f.time_ns - scene_.start_time_ns);
  for (const auto& w : scene_.people) {
    const WalkerState st = walker_state(w, t);
    f.points.push_back(metrics::TruthPoint{w.id, w.tag, {st.pos.x(), st.pos.y()}});
  }
  return f;
}

std::vector<BodyPart> Simulator::parts(int frame) const {
  const double t = ns_to_seconds(scene_.frame_time(frame) - scene_.start_time_ns);
  std::vector<BodyPart> all;
  for (std::size_t i = 0; i < scene_.people.size(); ++i) {
    const auto& w = scene_.people[i];
    auto p = body_parts(w, walker_state(w, t));
    for (auto& part : p) part.person = static_cast<int>(i);
    all.insert(all.end(), std::make_move_iterator(p.begin()), std::make_move_iterator(p.end()));
  }
  return all;
}

void Simulator::render_colour(int frame, std::size_t camera, const std::vector<BodyPart>& parts,
                              cv::Mat& out) const {
  renderers_.at(camera)->render_colour(parts, lighting(frame, camera),
                                       mix(scene_.seed, camera, static_cast<std::uint64_t>(frame)),
                                       out);
}

void Simulator::render_mask(int, std::size_t camera, const std::vector<BodyPart>& parts, cv::Mat& out) const {
  renderers_.at(camera)->render_mask(parts, out);
}

Result<RunStats> run_simulation(const Simulator& sim, const OutputOptions& opt, Clock& clock) {
  namespace fs = std::filesystem;
  const Scene& scene = sim.scene();
  std::error_code ec;
  fs::create_directories(opt.out_dir, ec);
  if (ec) return Status::error(opt.out_dir.string() + ": cannot create: " + ec.message());
  const std::size_t ncams = sim.camera_count();
  std::vector<std::string> cam_ids;
  for (const auto& c : scene.cameras) cam_ids.push_back(c.id());
  for (const auto& id : cam_ids) {
    if (opt.masks) fs::create_directories(opt.out_dir / "masks" / id, ec);
    if (!ec && opt.png) fs::create_directories(opt.out_dir / "frames" / id, ec);
    if (!ec && opt.video) fs::create_directories(opt.out_dir / "video", ec);
    if (ec) return Status::error(opt.out_dir.string() + ": cannot create subfolders: " + ec.message());
  }
  const int frames = sim.frame_count();
  RunStats stats;
  stats.frames = frames;
  stats.cameras = ncams;
  stats.uwb_readings = sim.uwb().size();

  // Small files first: manifest, frame times, UWB log.
  {
    std::ofstream m(opt.out_dir / "manifest.txt");
    m << "room: " << scene.room.id() << "\nseed: " << scene.seed << "\nduration_s: " << scene.duration_s
      << "\nfps: " << scene.fps() << "\nframes: " << frames << "\nstart_time_ns: " << scene.start_time_ns
      << "\ncameras:";
    for (const auto& id : cam_ids) m << ' ' << id;
    m << "\npeople:";
    for (const auto& w : scene.people) m << ' ' << w.id << (w.tag.empty() ? "" : "(tag " + w.tag + ")");
    m << "\nuwb_readings: " << sim.uwb().size() << "\n";
    // The hard-room features, only when the scenario sets them.
    bool pauses = false;
    for (const auto& w : scene.people) pauses = pauses || !w.stops.empty();
    if (pauses) {
      m << "pauses:";
      for (const auto& w : scene.people) {
        for (const auto& st : w.stops)
          m << ' ' << w.id << '@' << st.at << "m+" << st.duration << 's';
      }
      m << '\n';
    }
    if (!scene.light_changes.empty()) {
      m << "light_events:";
      for (const auto& c : scene.light_changes) {
        m << ' '
          << (c.lamp < 0 ? std::string("global")
                         : scene.lamps[static_cast<std::size_t>(c.lamp)].name)
          << '@' << c.time << "s=" << c.level;
      }
      m << '\n';
    }
    if (scene.person_shadows)
      m << "person_shadows: factor " << scene.person_shadows->factor << '\n';
    if (!scene.exposure.empty()) {
      m << "auto_exposure:";
      for (const auto& id : cam_ids) {
        if (const auto* e = scene.exposure_of(id))
          m << ' ' << id << "(tau " << e->time_constant << " s)";
      }
      m << '\n';
    }
    std::ofstream u(opt.out_dir / "uwb.csv");
    u << metrics::kUwbHeader << '\n';
    for (const auto& r : sim.uwb()) {
      metrics::write_uwb_row(u, metrics::UwbSample{r.tag, r.time_ns, r.rtls.x(), r.rtls.y(), r.rtls.z(), r.sigma});
    }
    if (!m || !u) return Status::error(opt.out_dir.string() + ": cannot write manifest.txt or uwb.csv");
  }

  // Live UWB packets, paced by the clock, on their own thread.
  UdpSender udp;
  std::thread udp_thread;
  std::atomic<std::size_t> sent{0};
  if (!opt.uwb_udp.empty()) {
    if (Status st = udp.open(opt.uwb_udp); !st.ok()) return st;
    const TimeNs wall0 = clock.now_ns();
    udp_thread = std::thread([&, wall0] {
      for (const auto& r : sim.uwb()) {
        clock.sleep_until(wall0 + (r.time_ns - scene.start_time_ns));
        if (udp.send(encode_location_packet(r))) sent.fetch_add(1);
      }
    });
  }

  std::vector<cv::VideoWriter> writers(ncams);
  if (opt.video) {
    for (std::size_t c = 0; c < ncams; ++c) {
      const auto path = (opt.out_dir / "video" / (cam_ids[c] + ".avi")).string();
      const auto& cam = scene.cameras[c];
      writers[c].open(path, cv::VideoWriter::fourcc('M', 'J', 'P', 'G'), scene.fps(),
                      cv::Size(cam.image_width(), cam.image_height()));
      if (!writers[c].isOpened()) {
        if (udp_thread.joinable()) udp_thread.join();
        return Status::error(path + ": OpenCV cannot open an MJPG video writer");
      }
    }
  }
  std::ofstream truth(opt.out_dir / "truth.csv");
  std::ofstream times(opt.out_dir / "frames.csv");
  truth << metrics::kTruthHeader << '\n';
  times << "frame,time_ns\n";
  if (opt.threads > 0) cv::setNumThreads(opt.threads);
  const std::vector<int> png_params{cv::IMWRITE_PNG_COMPRESSION, 1};
  // Masks are 0 / 255: a 1-bit PNG, read back by OpenCV as 0 / 255.
  const std::vector<int> mask_params{cv::IMWRITE_PNG_COMPRESSION, 1, cv::IMWRITE_PNG_BILEVEL, 1};
  std::atomic<bool> write_failed{false};
  const auto t0 = std::chrono::steady_clock::now();
  struct Scratch {
    cv::Mat colour, mask;
  };
  std::vector<Scratch> scratch(ncams);
  for (int f = 0; f < frames; ++f) {
    const auto parts = sim.parts(f);
    cv::parallel_for_(cv::Range(0, static_cast<int>(ncams)), [&](const cv::Range& range) {
      for (int c = range.start; c < range.end; ++c) {
        auto& s = scratch[c];
        if (opt.video || opt.png) {
          sim.render_colour(f, c, parts, s.colour);
          if (opt.video) writers[c].write(s.colour);
          if (opt.png && !cv::imwrite((opt.out_dir / "frames" / cam_ids[c] / frame_name(f)).string(), s.colour, png_params)) {
            write_failed = true;
          }
        }
        if (opt.masks) {
          sim.render_mask(f, c, parts, s.mask);
          if (!cv::imwrite((opt.out_dir / "masks" / cam_ids[c] / frame_name(f)).string(), s.mask, mask_params)) {
            write_failed = true;
          }
        }
      }
    });
    if (write_failed) break;
    const auto gt = sim.truth(f);
    times << f << ',' << gt.time_ns << '\n';
    for (const auto& p : gt.points) metrics::write_truth_row(truth, f, gt.time_ns, p);
    if (opt.progress) opt.progress(f + 1, frames);
  }
  stats.render_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  for (auto& w : writers) w.release();
  if (udp_thread.joinable()) udp_thread.join();
  stats.udp_packets = sent.load();
  truth.close();
  times.close();
  if (write_failed) return Status::error(opt.out_dir.string() + ": cannot write a PNG file");
  if (!truth || !times) return Status::error(opt.out_dir.string() + ": cannot write truth.csv or frames.csv");
  return stats;
}

}  // namespace pomnet::sim
