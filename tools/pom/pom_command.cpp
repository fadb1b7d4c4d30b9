#include <cstdio>

#include "pomnet/tools/commands.hpp"

namespace pomnet::tools {

int run_pom(int, char**) {
  std::fprintf(stderr, "pomnet pom: not built yet\n");
  return 2;
}

}  // namespace pomnet::tools
