// pomnet: one executable, one subcommand per tool. Each subcommand is a
// function in its own library under tools/<name>/, listed once in
// command_list.inc; it parses its own options (pomnet/options/options.hpp).
#include <string_view>

#include "pomnet/options/options.hpp"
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

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"The pomnet tools; `pomnet <command> --help` describes each command.", "pomnet"};
  pomnet::options::setup(app, "<command> [options]\n       pomnet <command> --help");
  for (const auto& c : kCommands) {
    // The command's own arguments, --help included, go to its function.
    app.add_subcommand(c.name, c.summary)->prefix_command()->set_help_flag();
  }
  app.require_subcommand(1);
  if (argc >= 2 && std::string_view(argv[1]) == "help") {
    const char* help[] = {argv[0], "--help"};
    return pomnet::options::parse(app, 2, help).value_or(pomnet::kExitOk);
  }
  if (const auto code = pomnet::options::parse(app, argc, argv)) return *code;
  for (const auto& c : kCommands) {
    if (argv[1] == std::string_view(c.name)) return c.run(argc - 1, argv + 1);
  }
  return pomnet::kExitUsage;  // not reached: CLI11 refused anything else
}
