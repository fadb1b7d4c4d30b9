# ctest script: `cmake --install` into a fresh prefix, then check that the
# binaries, units, profiles, env examples and rooms are there, that the units
# run <prefix>/bin, and (when systemd-analyze exists) that they verify.
# Arguments: -DBUILD_DIR=... -DPREFIX=...
file(REMOVE_RECURSE "${PREFIX}")
execute_process(COMMAND "${CMAKE_COMMAND}" --install "${BUILD_DIR}" --prefix "${PREFIX}"
                RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE out)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "cmake --install failed:\n${out}")
endif()
set(expected
    bin/pomnet bin/pomnet-edge-camera bin/pomnet-edge-uwb bin/pomnet-fusion-server
    lib/systemd/system/pomnet-edge-camera@.service lib/systemd/system/pomnet-edge-uwb@.service
    lib/systemd/system/pomnet-fusion-server@.service lib/systemd/system/pomnet-discovery-server@.service
    share/pomnet/profiles/lan-multicast.xml share/pomnet/profiles/lan-unicast.xml
    share/pomnet/profiles/lan-discovery-server-client.xml share/pomnet/profiles/pomnet-qos.xml
    share/pomnet/profiles/loopback.xml share/pomnet/rooms/paper-room.textproto
    share/pomnet/env/pomnet.env share/pomnet/env/edge-camera-cam0.env share/pomnet/env/edge-uwb-lab.env
    share/pomnet/env/fusion-server-east.env share/pomnet/env/fusion-server-east-standby.env
    share/doc/pomnet/LAN.md)
foreach(f IN LISTS expected)
  if(NOT EXISTS "${PREFIX}/${f}")
    message(FATAL_ERROR "not installed: ${PREFIX}/${f}")
  endif()
endforeach()
foreach(unit pomnet-edge-camera pomnet-edge-uwb pomnet-fusion-server)
  file(READ "${PREFIX}/lib/systemd/system/${unit}@.service" text)
  if(NOT text MATCHES "ExecStart=${PREFIX}/bin/${unit} ")
    message(FATAL_ERROR "${unit}@.service does not run ${PREFIX}/bin/${unit}:\n${text}")
  endif()
  if(NOT text MATCHES "Restart=on-failure" OR NOT text MATCHES "EnvironmentFile=/etc/pomnet/")
    message(FATAL_ERROR "${unit}@.service lacks Restart=on-failure or its EnvironmentFile")
  endif()
endforeach()
file(READ "${PREFIX}/lib/systemd/system/pomnet-fusion-server@.service" text)
if(NOT text MATCHES "--ownership-strength \\$[{]POMNET_OWNERSHIP_STRENGTH[}]")
  message(FATAL_ERROR "pomnet-fusion-server@.service does not pass its ownership strength:\n${text}")
endif()
find_program(SYSTEMD_ANALYZE systemd-analyze)
if(SYSTEMD_ANALYZE)
  # Templates verify as instances.
  set(units)
  file(GLOB templates "${PREFIX}/lib/systemd/system/*@.service")
  foreach(t IN LISTS templates)
    get_filename_component(name "${t}" NAME)
    string(REPLACE "@." "@check." inst "${name}")
    configure_file("${t}" "${PREFIX}/verify/${inst}" COPYONLY)
    list(APPEND units "${PREFIX}/verify/${inst}")
  endforeach()
  execute_process(COMMAND "${SYSTEMD_ANALYZE}" verify --man=no ${units}
                  RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE out)
  if(NOT rc EQUAL 0 OR out MATCHES "Unknown|ignoring|rror")
    message(FATAL_ERROR "systemd-analyze verify:\n${out}")
  endif()
endif()
file(REMOVE_RECURSE "${PREFIX}")
message(STATUS "install tree OK")
