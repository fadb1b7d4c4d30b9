#pragma once
// Which kernels the fast POM solver runs, chosen at run time among those the
// CPU has: vector kernels written once with Google Highway and compiled for
// every target of the architecture (AVX2; NEON, SVE), hand-written AVX-512
// ones, or the portable scalar kernels. Pure: standard library only.

#include <string>
#include <string_view>
#include <vector>

#include "pomnet/status.hpp"

namespace pomnet::pom {

enum class KernelTarget {
  automatic,  // the best this CPU has: avx512, avx2 (x86-64); sve, neon (arm64); else scalar
  scalar,     // portable C++ (std::exp, std::log), every CPU
  avx2,       // x86-64 with AVX2 and FMA
  avx512,     // x86-64 with AVX-512 F, DQ, VL
  neon,       // arm64 Advanced SIMD
  sve,        // arm64 SVE or SVE2 (any vector length; at most 8 doubles used)
};

// "auto", "scalar", "avx2", "avx512", "neon", "sve".
const char* kernel_target_name(KernelTarget target);
// Parses those names; the error lists the names this build and CPU can run.
Result<KernelTarget> parse_kernel_target(std::string_view name);
// The targets this build has kernels for and this CPU can run, best first,
// scalar last (never automatic).
std::vector<KernelTarget> available_kernel_targets();
// What automatic picks on this CPU.
KernelTarget best_kernel_target();
// "avx512, avx2, scalar": for help texts and error messages.
std::string available_kernel_target_names();

}  // namespace pomnet::pom
