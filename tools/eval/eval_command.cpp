#include <cstdio>

#include "pomnet/tools/commands.hpp"

namespace pomnet::tools {

int run_eval(int, char**) {
  std::fprintf(stderr, "pomnet eval: not built yet\n");
  return 2;
}

}  // namespace pomnet::tools
