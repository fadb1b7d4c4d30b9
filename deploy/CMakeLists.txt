# deploy: what `cmake --install` puts under the prefix besides the binaries
# (which their own directories install into bin/):
#   share/pomnet/profiles/   Fast DDS XML profiles (deploy/profiles/*.xml)
#   share/pomnet/rooms/      example room descriptions
#   share/pomnet/scenarios/  simulator scenarios
#   share/pomnet/env/        example /etc/pomnet/*.env files
#   share/doc/pomnet/LAN.md  the deployment guide
#   lib/systemd/system/      templated units, ExecStart pointing at <prefix>/bin
# The units are written at install time, so `cmake --install build --prefix P`
# gives units that run P/bin/... whatever prefix was configured.

install(DIRECTORY profiles/ DESTINATION ${CMAKE_INSTALL_DATADIR}/pomnet/profiles FILES_MATCHING PATTERN "*.xml")
install(DIRECTORY rooms/ DESTINATION ${CMAKE_INSTALL_DATADIR}/pomnet/rooms FILES_MATCHING PATTERN "*.textproto")
install(DIRECTORY scenarios/ DESTINATION ${CMAKE_INSTALL_DATADIR}/pomnet/scenarios
        FILES_MATCHING PATTERN "*.textproto")
install(DIRECTORY env/ DESTINATION ${CMAKE_INSTALL_DATADIR}/pomnet/env FILES_MATCHING PATTERN "*.env")
install(FILES LAN.md DESTINATION ${CMAKE_INSTALL_DOCDIR})

set(POMNET_SYSTEMD_UNITS
    pomnet-edge-camera@.service
    pomnet-edge-uwb@.service
    pomnet-fusion-server@.service
    pomnet-discovery-server@.service)
set(POMNET_SYSTEMD_UNIT_DIR "lib/systemd/system" CACHE STRING "Where the systemd units go, relative to the prefix")
foreach(unit IN LISTS POMNET_SYSTEMD_UNITS)
  set(src "${CMAKE_CURRENT_SOURCE_DIR}/systemd/${unit}.in")
  set(tmp "${CMAKE_CURRENT_BINARY_DIR}/systemd/${unit}")
  install(CODE "
    set(POMNET_BIN_DIR \"\${CMAKE_INSTALL_PREFIX}/${CMAKE_INSTALL_BINDIR}\")
    set(POMNET_DOC_DIR \"\${CMAKE_INSTALL_PREFIX}/${CMAKE_INSTALL_DOCDIR}\")
    configure_file(\"${src}\" \"${tmp}\" @ONLY)
    file(INSTALL DESTINATION \"\${CMAKE_INSTALL_PREFIX}/${POMNET_SYSTEMD_UNIT_DIR}\" TYPE FILE FILES \"${tmp}\")
  ")
endforeach()
