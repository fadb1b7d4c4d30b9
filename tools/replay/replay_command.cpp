#include <cstdio>

#include "pomnet/tools/commands.hpp"

namespace pomnet::tools {

int run_replay(int, char**) {
  std::fprintf(stderr, "pomnet replay: not built yet\n");
  return 2;
}

}  // namespace pomnet::tools
