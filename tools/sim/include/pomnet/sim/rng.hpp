#pragma once
// The simulator's random numbers: std::mt19937_64 (fully specified by the
// standard) with distributions written here, so that one seed gives the same
// numbers with any standard library.

#include <cstdint>
#include <random>

namespace pomnet::sim {

class Rng {
 public:
  explicit Rng(std::uint64_t seed) : engine_(seed) {}
  // A generator for a named sub-stream (e.g. one per tag or camera), so that
  // adding one consumer does not shift the numbers of the others.
  Rng fork(std::uint64_t stream) const;

  std::uint64_t next() { return engine_(); }
  double uniform();                       // [0, 1), 53 bits
  double uniform(double lo, double hi) { return lo + (hi - lo) * uniform(); }
  double normal();                        // N(0, 1), Marsaglia polar method
  double normal(double mean, double sigma) { return mean + sigma * normal(); }
  bool bernoulli(double p) { return uniform() < p; }

 private:
  std::mt19937_64 engine_;
  bool has_spare_ = false;
  double spare_ = 0;
};

}  // namespace pomnet::sim
