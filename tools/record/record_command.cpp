#include <cstdio>

#include "pomnet/tools/commands.hpp"

namespace pomnet::tools {

int run_record(int, char**) {
  std::fprintf(stderr, "pomnet record: not built yet\n");
  return 2;
}

}  // namespace pomnet::tools
