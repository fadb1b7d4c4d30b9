#include "pomnet/pom/uwb_term.hpp"

#include <cmath>
#include <limits>
#include <numbers>
#include <string>

namespace pomnet::pom {

Status uwb_term(std::span<const Point2> cells, std::span<const TagReading> readings,
                const UwbTermParams& params, std::vector<double>& out) {
  if (!std::isfinite(params.alpha) || params.alpha < 0) {
    return Status::error("uwb term: alpha must be finite and >= 0, got " + std::to_string(params.alpha));
  }
  if (!std::isfinite(params.beta) || params.beta <= 0) {
    return Status::error("uwb term: beta must be finite and > 0, got " + std::to_string(params.beta));
  }
  for (std::size_t t = 0; t < readings.size(); ++t) {
    const TagReading& r = readings[t];
    if (!std::isfinite(r.x) || !std::isfinite(r.y)) {
      return Status::error("uwb term: reading " + std::to_string(t) + " has a non-finite position");
    }
    if (!std::isfinite(r.sigma) || !(r.sigma > 0)) {
      return Status::error("uwb term: reading " + std::to_string(t) + " has sigma " + std::to_string(r.sigma) +
                           " (must be finite and > 0)");
    }
  }
  for (std::size_t k = 0; k < cells.size(); ++k) {
    if (!std::isfinite(cells[k].x) || !std::isfinite(cells[k].y)) {
      return Status::error("uwb term: cell " + std::to_string(k) + " has a non-finite centre");
    }
  }
  out.assign(cells.size(), 0.0);
  if (readings.empty()) return Status::ok_status();
  const double log_beta = std::log(params.beta);
  const double log_alpha = params.alpha > 0 ? std::log(params.alpha) : -std::numeric_limits<double>::infinity();
  for (std::size_t k = 0; k < cells.size(); ++k) {
    // log max_t G_t = max_t log G_t.
    double log_g = -std::numeric_limits<double>::infinity();
    for (const TagReading& r : readings) {
      const double dx = cells[k].x - r.x;
      const double dy = cells[k].y - r.y;
      // In terms of d / sigma and log sigma: no underflow of sigma^2.
      const double d = std::hypot(dx, dy) / r.sigma;
      const double lg = -0.5 * d * d - std::log(2 * std::numbers::pi) - 2 * std::log(r.sigma);
      log_g = std::max(log_g, lg);
    }
    // log(exp(u) + beta) with u = log alpha + log G, stably.
    const double u = log_alpha + log_g;
    if (u == -std::numeric_limits<double>::infinity()) {
      out[k] = log_beta;
    } else if (u > log_beta) {
      out[k] = u + std::log1p(std::exp(log_beta - u));
    } else {
      out[k] = log_beta + std::log1p(std::exp(u - log_beta));
    }
  }
  return Status::ok_status();
}

}  // namespace pomnet::pom
