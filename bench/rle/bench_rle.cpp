// bench_rle: pomnet RLE against PNG (cv::imencode) and a raw bit-packed mask,
// bytes per frame and encode / decode time, on
//   (a) the original POM program's background-subtraction views (160x120,
//       POMNET_SHARED_DIR/pom-reference/images), and
//   (b) synthetic 640x480 silhouettes: 1-4 person-shaped blobs (head, torso,
//       arms, legs; 60-200 px wide, 150-400 px tall) with ragged edges and a
//       little salt-and-pepper noise, like background-subtraction output.
// Targets (issue 2): RLE no larger than PNG on silhouettes, and at least 10x
// faster to encode. Prints one table per set and whether each target is met.
//
// Usage: bench_rle [--frames N] [--reps N] [--images DIR]
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <functional>
#include <random>
#include <string>
#include <vector>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "pomnet/options/options.hpp"
#include "pomnet/clock.hpp"
#include "pomnet/rle.hpp"

namespace {

namespace fs = std::filesystem;
using Bytes = std::vector<std::uint8_t>;

// CPU time of this thread in microseconds: the machine the figures come from
// may be shared, and wall time would count other processes' slices.
double cpu_us() {
  return static_cast<double>(pomnet::thread_cpu_ns()) / 1e3;
}

// ---------------------------------------------------------------------------
// Inputs (0/255 CV_8UC1)

std::vector<cv::Mat> load_reference(const fs::path& dir) {
  std::vector<fs::path> paths;
  if (fs::is_directory(dir)) {
    for (const auto& e : fs::directory_iterator(dir)) {
      if (e.path().extension() == ".png") paths.push_back(e.path());
    }
  }
  std::sort(paths.begin(), paths.end());
  std::vector<cv::Mat> masks;
  for (const auto& p : paths) {
    const cv::Mat grey = cv::imread(p.string(), cv::IMREAD_GRAYSCALE);
    if (grey.empty()) continue;
    cv::Mat m;
    cv::threshold(grey, m, 127, 255, cv::THRESH_BINARY);
    masks.push_back(m);
  }
  return masks;
}

void draw_limb(cv::Mat& m, cv::Point2f a, cv::Point2f b, float thickness) {
  const cv::Point2f d = b - a;
  const float len = std::max(1.0f, std::hypot(d.x, d.y));
  const cv::Point2f n(-d.y / len * thickness / 2, d.x / len * thickness / 2);
  const cv::Point pts[4] = {a + n, b + n, b - n, a - n};
  cv::fillConvexPoly(m, pts, 4, 255, cv::LINE_8);
}

void draw_person(cv::Mat& m, std::mt19937& rng) {
  std::uniform_real_distribution<float> u(0, 1);
  const float h = 150 + 250 * u(rng);
  const float w = std::clamp(h * (0.3f + 0.25f * u(rng)), 60.0f, 200.0f);
  const float cx = 60 + (static_cast<float>(m.cols) - 120) * u(rng);
  const float top = (static_cast<float>(m.rows) - h) * u(rng);
  const float head_h = 0.13f * h;
  const float head_w = std::max(12.0f, 0.25f * w);
  cv::ellipse(m, cv::Point2f(cx, top + head_h / 2), cv::Size2f(head_w / 2, head_h / 2), 0, 0, 360,
              255, cv::FILLED);
  const float shoulder = top + head_h;
  const float hip = top + 0.55f * h;
  const float torso_w = 0.55f * w;
  draw_limb(m, {cx, shoulder - 4}, {cx, shoulder + 10}, 0.3f * w);  // neck
  const cv::Point torso[4] = {{int(cx - torso_w / 2), int(shoulder + 6)},
                              {int(cx + torso_w / 2), int(shoulder + 6)},
                              {int(cx + torso_w * 0.42f), int(hip)},
                              {int(cx - torso_w * 0.42f), int(hip)}};
  cv::fillConvexPoly(m, torso, 4, 255);
  const float arm = 0.13f * w;
  const float swing = (u(rng) - 0.5f) * 0.5f * w;
  draw_limb(m, {cx - torso_w / 2, shoulder + 10}, {cx - w / 2 + swing * 0.2f, hip + 0.05f * h},
            arm);
  draw_limb(m, {cx + torso_w / 2, shoulder + 10}, {cx + w / 2 - swing * 0.2f, hip + 0.03f * h},
            arm);
  const float leg = 0.2f * w;
  const float stride = (u(rng) - 0.5f) * 0.6f * w;
  draw_limb(m, {cx - 0.15f * w, hip - 5}, {cx - 0.15f * w - stride / 2, top + h}, leg);
  draw_limb(m, {cx + 0.15f * w, hip - 5}, {cx + 0.15f * w + stride / 2, top + h}, leg);
}

cv::Mat make_silhouette(std::mt19937& rng, int width, int height) {
  cv::Mat shapes(height, width, CV_8UC1, cv::Scalar(0));
  std::uniform_int_distribution<int> people(1, 4);
  const int n = people(rng);
  for (int i = 0; i < n; ++i) draw_person(shapes, rng);
  // Ragged edges: blur the shapes into a soft band a few pixels wide, perturb
  // the band (and only the band) with smooth and per-pixel noise, threshold.
  cv::Mat f;
  shapes.convertTo(f, CV_32F, 1.0 / 255);
  cv::GaussianBlur(f, f, cv::Size(0, 0), 2.5);
  cv::Mat coarse(height / 6, width / 6, CV_32F);
  cv::Mat fine(height, width, CV_32F);
  cv::theRNG().state = rng();
  cv::randn(coarse, 0, 0.25);
  cv::randn(fine, 0, 0.12);
  cv::resize(coarse, coarse, cv::Size(width, height), 0, 0, cv::INTER_LINEAR);
  cv::Mat band = (f > 0.03) & (f < 0.97);
  cv::Mat noise = coarse + fine;
  cv::add(f, noise, f, band);
  cv::Mat mask;
  cv::threshold(f, mask, 0.5, 255, cv::THRESH_BINARY);
  mask.convertTo(mask, CV_8U);
  // Salt in the background, pepper in the foreground.
  std::uniform_real_distribution<double> u(0, 1);
  for (int y = 0; y < height; ++y) {
    auto* row = mask.ptr<std::uint8_t>(y);
    for (int x = 0; x < width; ++x) {
      const double r = u(rng);
      if (row[x] == 0 && r < 0.0005) row[x] = 255;
      if (row[x] != 0 && r > 0.999) row[x] = 0;
    }
  }
  return mask;
}

// ---------------------------------------------------------------------------
// Codecs under test

struct Codec {
  std::string name;
  std::function<Bytes(const cv::Mat&)> encode;
  std::function<bool(const Bytes&, cv::Mat&)> decode;  // into a preallocated mask
};

Bytes bitpack(const cv::Mat& m) {
  const std::size_t n = m.total();
  Bytes out((n + 7) / 8, 0);
  const std::uint8_t* p = m.ptr<std::uint8_t>(0);
  for (std::size_t i = 0; i < n; i += 8) {
    std::uint8_t b = 0;
    const std::size_t end = std::min(n, i + 8);
    for (std::size_t j = i; j < end; ++j) b = static_cast<std::uint8_t>(b | ((p[j] != 0) << (j - i)));
    out[i / 8] = b;
  }
  return out;
}

bool bitunpack(const Bytes& in, cv::Mat& m) {
  const std::size_t n = m.total();
  if (in.size() != (n + 7) / 8) return false;
  std::uint8_t* p = m.ptr<std::uint8_t>(0);
  for (std::size_t i = 0; i < n; ++i) p[i] = static_cast<std::uint8_t>(((in[i / 8] >> (i % 8)) & 1) * 255);
  return true;
}

Codec rle_codec(const std::string& name, pomnet::rle::Mode mode) {
  return {name,
          [mode](const cv::Mat& m) {
            return pomnet::rle::encode_mask(m.ptr<std::uint8_t>(0), m.cols, m.rows,
                                            static_cast<std::ptrdiff_t>(m.step[0]), mode);
          },
          [](const Bytes& b, cv::Mat& m) {
            return pomnet::rle::decode_mask(b, m.cols, m.rows, m.ptr<std::uint8_t>(0),
                                            static_cast<std::ptrdiff_t>(m.step[0]), 255)
                .ok();
          }};
}

Codec png_codec(const std::string& name, std::vector<int> params) {
  return {name,
          [params](const cv::Mat& m) {
            Bytes out;
            cv::imencode(".png", m, out, params);
            return out;
          },
          [](const Bytes& b, cv::Mat& m) {
            cv::imdecode(b, cv::IMREAD_GRAYSCALE, &m);
            return !m.empty();
          }};
}

// ---------------------------------------------------------------------------
// Measurement

struct Figures {
  std::string name;
  double bytes_per_frame = 0;
  std::vector<double> encode_us;  // per frame, one entry per repetition
  std::vector<double> decode_us;
  bool round_trip = true;
};

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

// Runs every codec once per repetition, in turn, so that all of them see the
// same machine conditions; ratios are then taken repetition by repetition.
// Each timed pass over the frames follows an untimed one of the same codec.
std::vector<Figures> measure(const std::vector<Codec>& codecs, const std::vector<cv::Mat>& frames,
                             int reps) {
  std::vector<Figures> figures(codecs.size());
  std::vector<std::vector<Bytes>> encoded(codecs.size(), std::vector<Bytes>(frames.size()));
  std::vector<cv::Mat> out;
  for (const auto& fr : frames) out.emplace_back(fr.size(), CV_8UC1);
  const auto n = static_cast<double>(frames.size());
  for (int r = 0; r < reps; ++r) {
    for (std::size_t c = 0; c < codecs.size(); ++c) {
      Figures& f = figures[c];
      // An untimed pass first, so that each codec is timed in its own steady
      // state (allocator and caches), not in the state the previous codec left.
      for (std::size_t i = 0; i < frames.size(); ++i) encoded[c][i] = codecs[c].encode(frames[i]);
      const double t0 = cpu_us();
      for (std::size_t i = 0; i < frames.size(); ++i) encoded[c][i] = codecs[c].encode(frames[i]);
      const double t1 = cpu_us();
      for (std::size_t i = 0; i < frames.size(); ++i) codecs[c].decode(encoded[c][i], out[i]);
      const double t2 = cpu_us();
      for (std::size_t i = 0; i < frames.size(); ++i) {
        f.round_trip &= codecs[c].decode(encoded[c][i], out[i]);
      }
      const double t3 = cpu_us();
      f.encode_us.push_back((t1 - t0) / n);
      f.decode_us.push_back((t3 - t2) / n);
      if (r == 0) {
        double total = 0;
        for (std::size_t i = 0; i < frames.size(); ++i) {
          total += static_cast<double>(encoded[c][i].size());
          f.round_trip &= cv::countNonZero(out[i] != frames[i]) == 0;
        }
        f.name = codecs[c].name;
        f.bytes_per_frame = total / n;
      }
    }
  }
  return figures;
}

// Median over repetitions of slow[r] / fast[r].
double speed_ratio(const std::vector<double>& slow, const std::vector<double>& fast) {
  std::vector<double> ratios;
  for (std::size_t r = 0; r < slow.size() && r < fast.size(); ++r) {
    ratios.push_back(slow[r] / fast[r]);
  }
  return median(ratios);
}

// Resized decode (straight to the POM view size) for information.
double measure_resized(const std::vector<cv::Mat>& frames, cv::Size dst, int reps) {
  std::vector<Bytes> encoded;
  for (const auto& m : frames) {
    encoded.push_back(pomnet::rle::encode_mask(m.ptr<std::uint8_t>(0), m.cols, m.rows,
                                               static_cast<std::ptrdiff_t>(m.step[0])));
  }
  cv::Mat out(dst, CV_8UC1);
  std::vector<double> t;
  for (int r = 0; r < reps; ++r) {
    const double t0 = cpu_us();
    for (std::size_t i = 0; i < frames.size(); ++i) {
      if (!pomnet::rle::decode_mask_resized(encoded[i], frames[i].cols, frames[i].rows, dst.width,
                                            dst.height, out.data,
                                            static_cast<std::ptrdiff_t>(out.step[0]))
               .ok()) {
        std::fprintf(stderr, "bench_rle: resized decode failed\n");
        std::exit(1);
      }
    }
    t.push_back((cpu_us() - t0) / static_cast<double>(frames.size()));
  }
  return median(t);
}

struct SetResult {
  Figures rle, png_default, png_best;
};

SetResult run_set(const std::string& title, const std::vector<cv::Mat>& frames, int reps) {
  double fg = 0;
  for (const auto& m : frames) fg += cv::countNonZero(m) / static_cast<double>(m.total());
  std::printf("\n== %s: %zu frames of %dx%d, %.1f%% foreground on average, median of %d reps ==\n",
              title.c_str(), frames.size(), frames[0].cols, frames[0].rows,
              100.0 * fg / static_cast<double>(frames.size()), reps);
  const std::vector<Codec> codecs = {
      rle_codec("pomnet RLE (automatic)", pomnet::rle::Mode::automatic),
      rle_codec("pomnet RLE mode 1 only", pomnet::rle::Mode::row_relative),
      rle_codec("pomnet RLE mode 0 only", pomnet::rle::Mode::plain_runs),
      png_codec("PNG imencode default", {}),
      png_codec("PNG level 9", {cv::IMWRITE_PNG_COMPRESSION, 9}),
      png_codec("PNG bilevel level 9", {cv::IMWRITE_PNG_COMPRESSION, 9, cv::IMWRITE_PNG_BILEVEL, 1}),
      {"raw bit-packed", bitpack, bitunpack},
  };
  const std::vector<Figures> all = measure(codecs, frames, reps);
  std::printf("%-26s %12s %12s %12s %14s %5s\n", "codec", "bytes/frame", "encode us", "decode us",
              "enc vs RLE", "ok");
  for (const Figures& f : all) {
    std::printf("%-26s %12.1f %12.2f %12.2f %13.1fx %5s\n", f.name.c_str(), f.bytes_per_frame,
                median(f.encode_us), median(f.decode_us), speed_ratio(f.encode_us, all[0].encode_us),
                f.round_trip ? "yes" : "NO");
  }
  const cv::Size view(frames[0].cols / 4 > 0 ? frames[0].cols / 4 : 1,
                      frames[0].rows / 4 > 0 ? frames[0].rows / 4 : 1);
  std::printf("%-26s %12s %12s %12.2f\n",
              ("RLE decode to " + std::to_string(view.width) + "x" + std::to_string(view.height)).c_str(),
              "", "", measure_resized(frames, view, reps));
  return {all[0], all[3], all[4]};
}

void verdict(const std::string& what, bool met, const std::string& detail) {
  std::printf("  [%s] %s (%s)\n", met ? "MET" : "NOT MET", what.c_str(), detail.c_str());
}

}  // namespace

int main(int argc, char** argv) {
  int frames_n = 40;
  int reps = 9;
  fs::path images = fs::path(POMNET_SHARED_DIR) / "pom-reference" / "images";
  fs::path dump;
  {
    namespace options = pomnet::options;
    std::string images_dir = images.string(), dump_dir;
    CLI::App app{"pomnet RLE vs PNG vs raw bit-packed masks.", "bench_rle"};
    options::setup(app, "[options]");
    app.add_option("--frames", frames_n, "synthetic 640x480 silhouette frames")
        ->option_text("N")
        ->check(options::whole(1, 1000000));
    app.add_option("--reps", reps, "timing repetitions, the median is printed")
        ->option_text("N")
        ->check(options::whole(1, 1000000));
    app.add_option("--images", images_dir, "reference 160x120 views")->option_text("DIR");
    app.add_option("--dump", dump_dir, "also write the synthetic silhouettes there as PNG (default: not)")
        ->option_text("DIR");
    if (const auto code = options::parse(app, argc, argv)) return *code;
    images = images_dir;
    if (!dump_dir.empty()) dump = dump_dir;
  }
  cv::setNumThreads(1);
  {
    // Without this, glibc keeps mmapping zlib's buffers afresh on every small
    // PNG encode (about 0.6 ms each) until some large block has been freed;
    // one large encode puts malloc in the steady state PNG would see in a
    // long-running process, so PNG is not charged for it.
    std::vector<std::uint8_t> scratch;
    cv::imencode(".png", cv::Mat(480, 640, CV_8UC1, cv::Scalar(0)), scratch,
                 {cv::IMWRITE_PNG_COMPRESSION, 9});
  }
  std::printf(
      "bench_rle: OpenCV %s, one thread; times are thread CPU microseconds per frame\n",
      CV_VERSION);

  const std::vector<cv::Mat> reference = load_reference(images);
  if (reference.empty()) {
    std::printf("\n== reference views: none found in %s, skipped ==\n", images.string().c_str());
  } else {
    const SetResult r = run_set("reference views (" + images.string() + ")", reference, reps);
    std::printf("targets on the reference views (informative):\n");
    verdict("RLE no larger than PNG (default)", r.rle.bytes_per_frame <= r.png_default.bytes_per_frame,
            std::to_string(r.rle.bytes_per_frame) + " vs " + std::to_string(r.png_default.bytes_per_frame));
    verdict("RLE no larger than PNG (level 9)", r.rle.bytes_per_frame <= r.png_best.bytes_per_frame,
            std::to_string(r.rle.bytes_per_frame) + " vs " + std::to_string(r.png_best.bytes_per_frame));
    const double ratio = speed_ratio(r.png_default.encode_us, r.rle.encode_us);
    verdict("RLE encode >= 10x faster than PNG (default)", ratio >= 10,
            std::to_string(ratio) + "x");
  }

  std::mt19937 rng(20240611);
  std::vector<cv::Mat> silhouettes;
  for (int i = 0; i < frames_n; ++i) silhouettes.push_back(make_silhouette(rng, 640, 480));
  if (!dump.empty()) {
    fs::create_directories(dump);
    for (std::size_t i = 0; i < silhouettes.size(); ++i) {
      cv::imwrite((dump / ("silhouette-" + std::to_string(i) + ".png")).string(), silhouettes[i]);
    }
  }
  const SetResult s = run_set("synthetic silhouettes", silhouettes, reps);
  std::printf("targets on the 640x480 silhouettes (issue 2):\n");
  const bool small_default = s.rle.bytes_per_frame <= s.png_default.bytes_per_frame;
  const bool small_best = s.rle.bytes_per_frame <= s.png_best.bytes_per_frame;
  const double ratio = speed_ratio(s.png_default.encode_us, s.rle.encode_us);
  const bool fast = ratio >= 10;
  verdict("RLE no larger than PNG (default)", small_default,
          std::to_string(s.rle.bytes_per_frame) + " vs " + std::to_string(s.png_default.bytes_per_frame));
  verdict("RLE no larger than PNG (level 9)", small_best,
          std::to_string(s.rle.bytes_per_frame) + " vs " + std::to_string(s.png_best.bytes_per_frame));
  verdict("RLE encode >= 10x faster than PNG (default, the fastest PNG)", fast,
          std::to_string(ratio) + "x");
  const bool all_met = small_default && small_best && fast && s.rle.round_trip;
  std::printf("%s\n", all_met ? "all silhouette targets met" : "some silhouette targets NOT met");
  return 0;
}
