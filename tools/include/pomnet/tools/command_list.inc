// One line per subcommand: POMNET_COMMAND(name, function, summary).
// The function lives in tools/<name>/ and is declared in commands.hpp.
POMNET_COMMAND("demo", run_demo, "run a small local demo over DDS and print what flowed")
POMNET_COMMAND("pom", run_pom, "drop-in for the original POM program on a .pom file")
POMNET_COMMAND("import", run_import, "convert between room descriptions and reference .pom files")
POMNET_COMMAND("sim", run_sim, "simulate a room: videos, masks, UWB log and ground truth")
POMNET_COMMAND("eval", run_eval, "score detections or UWB readings against ground truth")
