#include <cstdio>

#include "pomnet/tools/commands.hpp"

namespace pomnet::tools {

int run_demo(int, char**) {
  std::fprintf(stderr, "pomnet demo: not built yet\n");
  return 2;
}

}  // namespace pomnet::tools
