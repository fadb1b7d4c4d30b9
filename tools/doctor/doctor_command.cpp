#include <cstdio>

#include "pomnet/tools/commands.hpp"

namespace pomnet::tools {

int run_doctor(int, char**) {
  std::fprintf(stderr, "pomnet doctor: not built yet\n");
  return 2;
}

}  // namespace pomnet::tools
