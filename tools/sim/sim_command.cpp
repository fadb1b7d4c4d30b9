#include <cstdio>

#include "pomnet/tools/commands.hpp"

namespace pomnet::tools {

int run_sim(int, char**) {
  std::fprintf(stderr, "pomnet sim: not built yet\n");
  return 2;
}

}  // namespace pomnet::tools
