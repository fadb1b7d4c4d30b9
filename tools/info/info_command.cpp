#include <cstdio>

#include "pomnet/tools/commands.hpp"

namespace pomnet::tools {

int run_info(int, char**) {
  std::fprintf(stderr, "pomnet info: not built yet\n");
  return 2;
}

}  // namespace pomnet::tools
