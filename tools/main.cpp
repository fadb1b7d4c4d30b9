// pomnet: one executable, one subcommand per tool. Each subcommand is a
// function in its own library under tools/<name>/.
#include <cstdio>
#include <cstring>
#include <string_view>

#include "pomnet/tools/commands.hpp"

namespace {

struct Command {
  const char* name;
  const char* summary;
  int (*run)(int argc, char** argv);  // argv[0] is the subcommand name
};

const Command kCommands[] = {
#define POMNET_COMMAND(name, fn, summary) {name, summary, &pomnet::tools::fn},
#include "pomnet/tools/command_list.inc"
#undef POMNET_COMMAND
};

void print_usage(std::FILE* out) {
  std::fprintf(out,
               "usage: pomnet <command> [options]\n"
               "       pomnet <command> --help\n\ncommands:\n");
  for (const auto& c : kCommands) std::fprintf(out, "  %-10s %s\n", c.name, c.summary);
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) {
    print_usage(stderr);
    return 2;
  }
  const std::string_view name = argv[1];
  if (name == "--help" || name == "-h" || name == "help") {
    print_usage(stdout);
    return 0;
  }
  for (const auto& c : kCommands) {
    if (name == c.name) return c.run(argc - 1, argv + 1);
  }
  std::fprintf(stderr, "pomnet: unknown command '%s'\n", argv[1]);
  print_usage(stderr);
  return 2;
}
