#pragma once
// The reference POM program's configuration format (.pom), as read by the
// original `pom` program (EPFL CVLab): one keyword per line, `#` comments.
//
//   ROOM <view width> <view height> <cameras> <locations>
//   RECTANGLE <camera> <location> <xmin> <ymin> <xmax> <ymax>   (inclusive)
//   RECTANGLE <camera> <location> notvisible
//   PRIOR p | SIGMA_IMAGE_DENSITY s2 | SMOOTHING_COEFFICIENT s
//   MAX_NB_SOLVER_ITERATIONS n | ERROR_MAX e | NB_STABLE_ERROR_FOR_CONVERGENCE n
//   PROBA_IGNORED p
//   INPUT_VIEW_FORMAT f | RESULT_VIEW_FORMAT f | RESULT_FORMAT f
//   CONVERGENCE_VIEW_FORMAT f       (f may contain %c camera, %f frame, %i iteration)
//   PROCESS <first frame> <number of frames>
//
// Tokens are separated by spaces, tabs or commas; a token may be "quoted".
// A line whose first token starts with `#` is a comment, and so is the rest of
// a line after a token starting with `#`. ROOM must come before RECTANGLE.
// ROOM's cameras x locations is at most 10,000,000 (every rectangle is held).
// Rectangles not given are "not visible". Every error is reported as
// "<file>:<line>: <message>".

#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "pomnet/pom_rect.hpp"
#include "pomnet/status.hpp"

namespace pomnet {

struct PomProcess {
  int first_frame = 0;
  int nb_frames = 0;
  friend bool operator==(const PomProcess&, const PomProcess&) = default;
};

// Everything a .pom file says. Optional parameters are empty when the file does
// not set them (the solver's defaults then apply).
struct PomFile {
  int view_width = 0;
  int view_height = 0;
  int nb_cameras = 0;
  int nb_locations = 0;
  // rectangles[camera][location]; sized nb_cameras x nb_locations by ROOM.
  std::vector<std::vector<PomRect>> rectangles;

  std::optional<double> prior;
  std::optional<double> sigma_image_density;
  std::optional<double> smoothing_coefficient;
  std::optional<int> max_nb_solver_iterations;
  std::optional<double> error_max;
  std::optional<int> nb_stable_error_for_convergence;
  std::optional<double> proba_ignored;

  std::string input_view_format;        // empty when not given
  std::string result_view_format;
  std::string result_format;
  std::string convergence_view_format;

  std::vector<PomProcess> processes;    // in file order

  bool has_room() const { return nb_cameras > 0; }
  friend bool operator==(const PomFile&, const PomFile&) = default;
};

// Parses .pom text; `file_name` only names the source in error messages.
Result<PomFile> parse_pom(std::string_view text, std::string_view file_name = "<pom>");
// Reads and parses a .pom file; an unreadable file is an error naming it.
Result<PomFile> read_pom_file(const std::string& path);

// Writes `pom` as .pom text that parse_pom reads back equal to `pom`
// (numbers with round-trip precision, formats quoted when they need it).
std::string write_pom(const PomFile& pom);
Status write_pom_file(const PomFile& pom, const std::string& path);

// Checks a file-name format: only %c, %f, %i (and nothing else after %).
Status check_pom_format(std::string_view format);
// Substitutes %c (camera), %f (frame), %i (iteration) in `format` with decimal
// integers, as the original program's pomsprintf does.
Result<std::string> format_pom_name(std::string_view format, int camera, int frame,
                                    int iteration = 0);

}  // namespace pomnet
