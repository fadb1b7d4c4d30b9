#include <cstdio>

#include "pomnet/tools/commands.hpp"

namespace pomnet::tools {

int run_import(int, char**) {
  std::fprintf(stderr, "pomnet import: not built yet\n");
  return 2;
}

}  // namespace pomnet::tools
