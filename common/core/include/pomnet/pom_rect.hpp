#pragma once
// The silhouette rectangle of a person standing on one grid cell, as seen by
// one camera in its POM view: inclusive pixel bounds, or not visible. The one
// type shared by the geometry, the reference .pom format and the solver.

namespace pomnet {

struct PomRect {
  int xmin = 0;
  int ymin = 0;
  int xmax = -1;  // inclusive; xmax < xmin means "not visible"
  int ymax = -1;

  static PomRect not_visible() { return {}; }
  bool visible() const { return xmax >= xmin && ymax >= ymin; }
  int width() const { return visible() ? xmax - xmin + 1 : 0; }
  int height() const { return visible() ? ymax - ymin + 1 : 0; }
  long area() const { return static_cast<long>(width()) * height(); }
  friend bool operator==(const PomRect&, const PomRect&) = default;
};

}  // namespace pomnet
