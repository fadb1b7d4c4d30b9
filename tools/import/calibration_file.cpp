#include "calibration_file.hpp"

#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <filesystem>
#include <initializer_list>
#include <opencv2/calib3d.hpp>
#include <sstream>
#include <string>

namespace pomnet::tools {
namespace {

// The numbers of a node, row-major, and their shape (rows x cols; a flat
// list is 1 x n).
struct Numbers {
  std::vector<double> values;
  int rows = 0;
  int cols = 0;
};

class FileReader {
 public:
  FileReader(std::string path, const cv::FileNode& root) : path_(std::move(path)), root_(root) {}

  // The first of `keys` present at the top level, or an empty string.
  std::string find(std::initializer_list<const char*> keys) const {
    for (const char* k : keys)
      if (!root_[k].isNone()) return k;
    return {};
  }

  Result<Numbers> numbers(const std::string& key) const {
    const cv::FileNode n = root_[key];
    Numbers out;
    if (n.isMap()) {
      if (n["data"].isNone()) return bad(key, "a map without the \"data\" of an OpenCV matrix");
      // OpenCV allocates rows x cols before it reads the data: a matrix
      // claiming more elements than its data holds would make a few bytes
      // of file ask for gigabytes. Each element takes at least one number.
      const cv::FileNode rows = n["rows"], cols = n["cols"];
      if (!rows.isInt() || !cols.isInt() || static_cast<int>(rows) < 0 ||
          static_cast<int>(cols) < 0 ||
          static_cast<double>(static_cast<int>(rows)) * static_cast<int>(cols) >
              static_cast<double>(n["data"].size()))
        return bad(key, "an OpenCV matrix whose rows x cols does not match its data");
      cv::Mat m;
      try {
        n >> m;
      } catch (const cv::Exception& e) {
        return bad(key, "not a readable OpenCV matrix (" + e.msg + ")");
      }
      if (m.empty() || m.channels() != 1) return bad(key, "not a one-channel OpenCV matrix");
      m.convertTo(m, CV_64F);
      out.rows = m.rows;
      out.cols = m.cols;
      out.values.assign(m.begin<double>(), m.end<double>());
    } else if (n.isSeq()) {
      out.rows = static_cast<int>(n.size());
      bool nested = false;
      for (auto it = n.begin(); it != n.end(); ++it) {
        const cv::FileNode e = *it;
        if (e.isSeq()) {
          nested = true;
          if (out.cols == 0) out.cols = static_cast<int>(e.size());
          if (static_cast<int>(e.size()) != out.cols) return bad(key, "rows of different lengths");
          for (auto jt = e.begin(); jt != e.end(); ++jt) {
            if (!(*jt).isInt() && !(*jt).isReal()) return bad(key, "expected numbers");
            out.values.push_back(static_cast<double>(*jt));
          }
        } else if (e.isInt() || e.isReal()) {
          if (nested) return bad(key, "mixes numbers and rows");
          out.values.push_back(static_cast<double>(e));
        } else {
          return bad(key, "expected numbers");
        }
      }
      if (!nested) {
        out.cols = out.rows;
        out.rows = 1;
      }
    } else if (n.isInt() || n.isReal()) {
      out.values.push_back(static_cast<double>(n));
      out.rows = out.cols = 1;
    } else if (n.isString()) {
      // "1.8 0.3 -0.2" (or with commas), as some tools write vectors.
      std::string text = n.string();
      for (char& c : text)
        if (c == ',' || c == ';' || c == '[' || c == ']') c = ' ';
      std::istringstream in(text);
      std::string word;
      while (in >> word) {
        char* end = nullptr;
        const double v = std::strtod(word.c_str(), &end);
        if (end != word.c_str() + word.size()) return bad(key, "not a number: \"" + word + "\"");
        out.values.push_back(v);
      }
      out.rows = 1;
      out.cols = static_cast<int>(out.values.size());
    } else {
      return bad(key, "expected numbers");
    }
    for (double v : out.values)
      if (!std::isfinite(v)) return bad(key, "numbers must be finite");
    return out;
  }

  Result<cv::Vec3d> vec3(const std::string& key) const {
    auto n = numbers(key);
    if (!n) return n.status();
    if (n->values.size() != 3)
      return bad(key, "needs 3 numbers, got " + std::to_string(n->values.size()));
    return cv::Vec3d(n->values[0], n->values[1], n->values[2]);
  }

  Result<cv::Matx33d> mat3(const std::string& key) const {
    auto n = numbers(key);
    if (!n) return n.status();
    if (n->values.size() != 9 || !((n->rows == 3 && n->cols == 3) || n->rows == 1 || n->cols == 1))
      return bad(
          key, "needs 3x3 numbers, got " + std::to_string(n->rows) + "x" + std::to_string(n->cols));
    cv::Matx33d m;
    for (int i = 0; i < 9; ++i) m.val[i] = n->values[static_cast<std::size_t>(i)];
    return m;
  }

  Result<int> integer(const std::string& key) const {
    auto n = numbers(key);
    if (!n) return n.status();
    if (n->values.size() != 1 || n->values[0] != std::floor(n->values[0]) || !(n->values[0] > 0) ||
        n->values[0] > 1e6)
      return bad(key, "needs one positive integer");
    return static_cast<int>(n->values[0]);
  }

  Status bad(const std::string& key, const std::string& what) const {
    return Status::error(path_ + ": " + key + ": " + what);
  }
  const std::string& path() const { return path_; }

 private:
  std::string path_;
  cv::FileNode root_;
};

// Each item comes from one file: where it came from, for messages.
struct Sources {
  std::string K, distortion, pose, size;
};

Status take(std::string& source, const std::string& path, const char* what) {
  if (!source.empty())
    return Status::error(path + ": gives the " + std::string(what) + " that " + source +
                         " already gave");
  source = path;
  return Status::ok_status();
}

// OpenCV 4.6's FileStorage parsers dereference null on some malformed files
// (an XML attribute without a quoted value; found by
// tests/calibrate/fuzz_calibration.cpp), which would end pomnet import with
// a segfault. So a file is parsed first in a child process, with the default
// action for the crash signals, and only one that did not crash it there is
// parsed here.
Status parse_in_child_first(const std::string& path) {
  std::fflush(nullptr);
  const pid_t pid = ::fork();
  if (pid < 0) return Status::ok_status();  // no child to spare: parse here
  if (pid == 0) {
    for (int sig : {SIGSEGV, SIGBUS, SIGFPE, SIGILL, SIGABRT}) std::signal(sig, SIG_DFL);
    int code = 1;
    try {
      cv::FileStorage fs(path, cv::FileStorage::READ);
      code = fs.isOpened() ? 0 : 1;
    } catch (...) {
    }
    ::_exit(code);
  }
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0) {
    if (errno != EINTR) return Status::ok_status();
  }
  if (WIFSIGNALED(status))
    return Status::error(
        path +
        ": not a calibration file OpenCV can read (YAML, XML or JSON): its parser crashed on "
        "it (signal " +
        std::to_string(WTERMSIG(status)) + ")");
  return Status::ok_status();
}

Status read_one(const std::string& path, Calibration& cal, Sources& from) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec))
    return Status::error(path + ": cannot open the calibration file");
  // YAML, XML and JSON are text: OpenCV 4.6's parsers dereference null on a
  // NUL byte (found by tests/calibrate/fuzz_calibration.cpp), so a file with
  // one, or one too big to be a calibration, never reaches them.
  {
    constexpr std::uintmax_t kMaxBytes = 16u << 20;
    const std::uintmax_t size = std::filesystem::file_size(path, ec);
    if (ec || size > kMaxBytes)
      return Status::error(path + ": not a calibration file (" +
                           (ec ? ec.message() : std::to_string(size) + " bytes, more than 16 MB") +
                           ")");
    // stdio, not an ifstream: g++ 12 warns (-Wnull-dereference) inside
    // libstdc++'s streambuf for an ifstream read here.
    std::string bytes(static_cast<std::size_t>(size), '\0');
    std::FILE* in = std::fopen(path.c_str(), "rb");
    const bool read = in != nullptr && std::fread(bytes.data(), 1, bytes.size(), in) == bytes.size();
    if (in != nullptr) std::fclose(in);
    if (!read) return Status::error(path + ": cannot read the calibration file");
    if (const auto nul = bytes.find('\0'); nul != std::string::npos)
      return Status::error(
          path +
          ": not a calibration file OpenCV can read (YAML, XML or JSON): a NUL byte at byte " +
          std::to_string(nul));
  }
  if (Status s = parse_in_child_first(path); !s) return s;
  cv::FileStorage fs;
  try {
    fs.open(path, cv::FileStorage::READ);
  } catch (const cv::Exception& e) {
    return Status::error(path +
                         ": not a calibration file OpenCV can read (YAML, XML or JSON): " + e.msg);
  } catch (const std::exception& e) {
    // OpenCV's parsers also let standard exceptions out (std::length_error
    // on a malformed string; found by tests/calibrate/fuzz_calibration.cpp).
    return Status::error(
        path + ": not a calibration file OpenCV can read (YAML, XML or JSON): " + e.what());
  }
  if (!fs.isOpened() || !fs.root().isMap())
    return Status::error(path + ": not a calibration file OpenCV can read (YAML, XML or JSON)");
  const FileReader f(path, fs.root());
  bool found = false;

  if (const auto key = f.find({"camera_matrix", "cameraMatrix", "K"}); !key.empty()) {
    auto K = f.mat3(key);
    if (!K) return K.status();
    const cv::Matx33d& k = *K;
    if (std::abs(k(1, 0)) > 1e-12 || std::abs(k(2, 0)) > 1e-12 || std::abs(k(2, 1)) > 1e-12 ||
        std::abs(k(2, 2) - 1) > 1e-12)
      return f.bad(key, "not a camera matrix [fx s cx; 0 fy cy; 0 0 1]");
    if (!(k(0, 0) > 0) || !(k(1, 1) > 0)) return f.bad(key, "fx and fy must be > 0");
    if (std::abs(k(0, 1)) > 1e-12)
      cal.notes.push_back(path + ": " + key + ": skew " + std::to_string(k(0, 1)) +
                          " ignored (pomnet, like OpenCV's "
                          "projection, has none)");
    if (Status s = take(from.K, path, "camera matrix"); !s) return s;
    cal.K = k;
    found = true;
  }
  if (const auto key =
          f.find({"distortion_coefficients", "distCoeffs", "dist_coeffs", "D", "dist"});
      !key.empty()) {
    auto n = f.numbers(key);
    if (!n) return n.status();
    const auto c = n->values.size();
    if (c != 0 && c != 4 && c != 5 && c != 8 && c != 12 && c != 14)
      return f.bad(
          key, "needs 0, 4, 5, 8, 12 or 14 coefficients (OpenCV order), got " + std::to_string(c));
    if (Status s = take(from.distortion, path, "distortion"); !s) return s;
    cal.distortion = n->values;
    found = true;
  }
  const auto rkey = f.find({"rvec", "R"});
  const auto tkey = f.find({"tvec", "t", "T"});
  if (!rkey.empty() && !f.find({"rvec"}).empty() && !f.find({"R"}).empty())
    return Status::error(path + ": gives both rvec and R; keep one");
  if (!rkey.empty() || !tkey.empty()) {
    if (rkey.empty()) return f.bad(tkey, "a translation without a rotation (rvec or R)");
    if (tkey.empty()) return f.bad(rkey, "a rotation without a translation (tvec, t or T)");
    cv::Vec3d rvec;
    if (rkey == "rvec") {
      auto r = f.vec3(rkey);
      if (!r) return r.status();
      rvec = *r;
    } else {
      auto R = f.mat3(rkey);
      if (!R) return R.status();
      const cv::Matx33d err = R->t() * (*R) - cv::Matx33d::eye();
      if (cv::norm(err, cv::NORM_INF) > 1e-6 || cv::determinant(*R) < 0)
        return f.bad(rkey, "not a rotation matrix (R^T R must be I, det R = +1)");
      cv::Rodrigues(*R, rvec);
    }
    auto t = f.vec3(tkey);
    if (!t) return t.status();
    if (Status s = take(from.pose, path, "pose"); !s) return s;
    cal.rvec = rvec;
    cal.tvec = *t;
    found = true;
  }
  for (const auto& [wk, hk] :
       {std::pair{"image_width", "image_height"}, std::pair{"width", "height"}}) {
    const bool w = !f.find({wk}).empty(), h = !f.find({hk}).empty();
    if (!w && !h) continue;
    if (w != h)
      return Status::error(path + ": gives " + (w ? wk : hk) + " without " + (w ? hk : wk));
    auto width = f.integer(wk);
    if (!width) return width.status();
    auto height = f.integer(hk);
    if (!height) return height.status();
    if (Status s = take(from.size, path, "image size"); !s) return s;
    cal.image_size = cv::Size(*width, *height);
    found = true;
    break;
  }
  if (!found)
    return Status::error(
        path +
        ": no calibration in it: none of camera_matrix/cameraMatrix/K, "
        "distortion_coefficients/distCoeffs/dist_coeffs/D/dist, rvec/R with tvec/t/T, "
        "image_width/image_height");
  return Status::ok_status();
}

}  // namespace

Result<Calibration> read_calibration(const std::vector<std::string>& paths) {
  Calibration cal;
  Sources from;
  for (const auto& path : paths) {
    // Reading the nodes of a parsed file may throw too (cv::Exception on a
    // node of an unexpected type): one seam turns it into an error.
    Status s;
    try {
      s = read_one(path, cal, from);
    } catch (const std::exception& e) {
      s = Status::error(path + ": not a calibration file OpenCV can read: " + e.what());
    }
    if (!s) return s;
  }
  if (cal.distortion && !cal.K)
    return Status::error(from.distortion +
                         ": gives a distortion but no file gives the camera matrix it belongs to");
  return cal;
}

}  // namespace pomnet::tools
