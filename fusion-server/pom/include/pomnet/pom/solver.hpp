#pragma once
// The Probabilistic Occupancy Map fixed point (Fleuret et al., TPAMI 2008),
// computed exactly as the original POM program does (../shared/POM-MATH.md):
// absence probabilities a_k start at 1 - prior_k; each iteration builds, per
// camera, the average synthetic image N_c = prod of a_k over the rectangles
// covering a pixel, compares it with the binary view under "cell k present"
// and "cell k absent", adds the log-likelihood ratios over cameras (plus an
// optional constant non-visual term), and updates a_k with smoothing, until
// the largest change stays under the tolerance for `stable_iterations`
// iterations in a row or `max_iterations` is reached.
//
// Two implementations behind one interface, same answers:
//   naive — step 1 literally: multiply a_k over every rectangle's area, then
//           integral images; O(sum of rectangle areas) per camera-iteration.
//   fast  — one sweep per camera-iteration over the rows where rectangles
//           open or close, touching only those rectangles' columns: per
//           column, the running sum of log a_k (N = its exp, multiplied by
//           each row's change, exp(sum) again only near underflow) and the
//           column prefixes of N and N*B kept as base + N * (row, or column
//           prefix of the view); at each such row the prefixes are summed
//           along x so each rectangle reads its two sums in O(1).
//           O(sum over those rows of their rectangles' column union + cells)
//           per camera-iteration, no per-pixel work; vector kernels for the
//           best target the CPU has (AVX-512, AVX2, SVE, NEON; chosen at run
//           time, or forced: SolverOptions::kernels), scalar otherwise;
//           double precision throughout.
// A Solver object owns every buffer: solve() allocates nothing per iteration
// (and nothing per frame after the first). Pure: standard library only.

#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "pomnet/pom/kernel_target.hpp"
#include "pomnet/pom_rect.hpp"
#include "pomnet/status.hpp"

namespace pomnet::pom {

// Model and stopping parameters; defaults are the original program's.
struct Params {
  double prior = 0.01;          // P(occupied) of every cell when no per-cell prior is given
  double sigma2 = 0.01;         // variance of the normalised image distance (SIGMA_IMAGE_DENSITY)
  double unexplained = 0.01;    // share of the image that may stay unexplained (epsilon)
  double smoothing = 0.8;       // a_k <- s a_k + (1 - s) update
  double tolerance = 1e-4;      // convergence: largest |change of a_k| below this ...
  int stable_iterations = 5;    // ... for this many iterations in a row
  int max_iterations = 100;     // iteration cap
  double proba_ignored = 1.0;   // cells with a_k above this are left out of the synthetic images
};

// A camera's own view, where it is not the room's: cameras of different
// models have different view sizes, and a camera may have pixels that are no
// evidence either way (the blank corners of an undistorted view, a region the
// user masked out). Those pixels are left out of every sum of POM-MATH's
// steps 2 and 3 (as if the view were only its valid pixels): N, B and the
// image area count valid pixels only.
struct CameraView {
  int width = 0;   // 0: Geometry::view_width x view_height
  int height = 0;
  std::vector<std::uint8_t> valid;  // width * height row-major, 1 evidence, 0 not; empty: every pixel
};

// The static room: view sizes and each camera's rectangle per cell.
struct Geometry {
  int view_width = 0;   // every camera's view size, unless camera_views gives its own
  int view_height = 0;
  int nb_cells = 0;
  std::vector<std::vector<PomRect>> rectangles;  // [camera][cell], nb_cells each
  std::vector<CameraView> camera_views;          // empty, or one per camera
  int nb_cameras() const { return static_cast<int>(rectangles.size()); }
  int width(int camera) const;
  int height(int camera) const;
  // Camera's valid-pixel mask, or nullptr when every pixel is evidence.
  const std::uint8_t* valid(int camera) const;
};

// One camera's input view for a frame: width(c) * height(c) pixels,
// row-major, either a binary mask (bytes 0 or 1) or values in [0, 1] (the
// original reads a PNG as (R + G + B) / (3 * 255), grey levels included).
// Neither set: the camera is missing in this frame.
struct View {
  const std::uint8_t* mask = nullptr;
  const float* values = nullptr;
  static View missing() { return {}; }
  static View from_mask(const std::uint8_t* m) { return {m, nullptr}; }
  static View from_values(const float* v) { return {nullptr, v}; }
  bool present() const { return mask != nullptr || values != nullptr; }
};

// One frame: a view per camera (View::missing() for a camera absent this frame).
struct Frame {
  std::span<const View> views;
  std::span<const double> priors;         // per cell in (0, 1); empty: Params::prior
  std::span<const double> constant_term;  // per cell, added to the log ratio L_k; empty: none
};

// What the per-iteration callback sees, valid during the call only.
struct IterationInfo {
  int iteration = 0;                        // 0-based
  double max_change = 0;                    // e = max_k |change of a_k|
  std::span<const double> absence;          // a_k after this iteration's update
  // Per camera, the log ratio log phi(D1/A1) - log phi(D0/A0) of every cell this
  // iteration (the seed's -R_c, Table I); all zero for a missing camera.
  std::span<const std::vector<double>> camera_log_ratio;
};

class IterationObserver {
 public:
  virtual ~IterationObserver() = default;
  virtual void on_iteration(const IterationInfo& info) = 0;
};

struct Solution {
  std::vector<double> occupancy;  // q_k = 1 - a_k, per cell
  int iterations = 0;
  bool converged = false;         // the tolerance held stable_iterations times
};

enum class SolverKind { naive, fast };
const char* solver_kind_name(SolverKind kind);
Result<SolverKind> parse_solver_kind(std::string_view name);

struct SolverOptions {
  SolverKind kind = SolverKind::fast;
  int threads = 1;          // cameras solved in parallel on up to this many threads
  bool allow_simd = true;   // false: the scalar kernels, whatever `kernels` says (older spelling)
  // fast: which kernels; a target the build or CPU lacks makes create() fail.
  KernelTarget kernels = KernelTarget::automatic;
};

// The kernels create() gives a fast solver with these options (automatic
// resolved for this CPU; scalar for naive or allow_simd false). create()
// fails when the build or CPU lacks them.
KernelTarget kernel_target_for(const SolverOptions& options);

class Solver {
 public:
  virtual ~Solver();
  Solver(const Solver&) = delete;
  Solver& operator=(const Solver&) = delete;

  // Checks the geometry (rectangles inside the view, one per cell) and params.
  static Result<std::unique_ptr<Solver>> create(Geometry geometry, Params params,
                                                SolverOptions options = {});

  // Solves one frame into `out` (resized on first use, reused after).
  Status solve(const Frame& frame, Solution& out, IterationObserver* observer = nullptr);

  const Geometry& geometry() const { return geometry_; }
  const Params& params() const { return params_; }
  SolverKind kind() const { return options_.kind; }
  // The kernels the fast solver runs (never automatic; naive: scalar).
  KernelTarget kernel_target() const { return kernel_target_; }
  // Whether they are vector kernels (not scalar).
  bool uses_simd() const;

 protected:
  Solver(Geometry geometry, Params params, SolverOptions options);

  // Called once per frame for each present camera before the iterations.
  // `view` is converted to `values` (W*H, in [0, 1]) already.
  virtual void begin_frame(int camera, const float* values) = 0;
  // Called once per iteration, before the cameras, with the absence probabilities.
  virtual void begin_iteration(std::span<const double> absence) { (void)absence; }
  // Writes camera c's log ratio of every visible cell into ratio (size
  // nb_cells; the caller zeroes it once per frame, so the cells not visible
  // in c stay 0) for absence probabilities `absence`.
  virtual void camera_log_ratio(int camera, std::span<const double> absence, std::span<double> ratio) = 0;
  // Step 4 of an iteration with t[k] = log(p_k / (1 - p_k)) + L_k:
  // a_k <- s a_k + (1 - s) / (1 + exp(t[k])); returns max_k |change of a_k|.
  virtual double update_absence(std::span<double> absence, std::span<const double> t);
  Geometry geometry_;
  Params params_;
  SolverOptions options_;
  KernelTarget kernel_target_ = KernelTarget::scalar;

 private:
  class Pool;
  std::unique_ptr<Pool> pool_;
  std::vector<double> absence_;
  std::vector<double> frame_term_;  // per cell: log(p / (1 - p)) + the frame's constant term
  std::vector<double> total_;
  std::vector<std::vector<double>> per_camera_;
  std::vector<int> present_;
  std::vector<bool> blind_;  // per camera: no valid pixel at all
  std::vector<float> values_;  // one view converted to floats (invalid pixels 0)
};

// The probability that each pixel of camera c's average synthetic image stays
// off: prod over the visible rectangles covering it of (1 - q_k); row-major
// W*H, 1 where no rectangle covers. For result and convergence views.
void pixel_off_probability(const Geometry& geometry, int camera, std::span<const double> occupancy,
                     std::vector<double>& out);

}  // namespace pomnet::pom
