// One line per subcommand: POMNET_COMMAND(name, function, summary).
// The function lives in tools/<name>/ and is declared in commands.hpp.
POMNET_COMMAND("demo", run_room_demo, "run a whole simulated room over DDS and score it")
POMNET_COMMAND("dds-check", run_dds_check, "send every topic type between two participants; print what flowed")
POMNET_COMMAND("pom", run_pom, "drop-in for the original POM program on a .pom file")
POMNET_COMMAND("import", run_import, "convert between room descriptions and reference .pom files; import calibrations")
POMNET_COMMAND("calibrate", run_calibrate, "calibrate a camera of a room: intrinsics from a chessboard, pose from measured points")
POMNET_COMMAND("sim", run_sim, "simulate a room: videos, masks, UWB log and ground truth")
POMNET_COMMAND("eval", run_eval, "score detections or UWB readings against ground truth")
POMNET_COMMAND("record", run_record, "record DDS topics into MCAP files")
POMNET_COMMAND("replay", run_replay, "republish MCAP recordings with their original timing")
POMNET_COMMAND("info", run_info, "summarise an MCAP recording")
POMNET_COMMAND("doctor", run_doctor, "list the participants, topics and rooms seen on DDS, with rates")
POMNET_COMMAND("view", run_view, "show rooms live: Foxglove WebSocket bridge and a web page")
