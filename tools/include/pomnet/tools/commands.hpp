#pragma once
// The subcommands of the pomnet executable; see command_list.inc.

namespace pomnet::tools {

#define POMNET_COMMAND(name, fn, summary) int fn(int argc, char** argv);
#include "pomnet/tools/command_list.inc"
#undef POMNET_COMMAND

}  // namespace pomnet::tools
