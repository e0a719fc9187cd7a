# Install rules for running the project as a system (docs/deployment.md), included by the
# top-level CMakeLists.txt:  cmake --install build --prefix /opt/imp
#   bin/                 every executable that this build has (the arm bridge's are optional)
#   share/imp/profiles/  the Fast DDS profiles (deploy/profiles)
#   share/imp/{scenes,trajectories,experiments}/  as in deploy/: experiments name their scene and
#                        trajectory relative to themselves, so the layout is kept
#   lib/systemd/system/  the template units (deploy/systemd), paths set to the prefix
include(GNUInstallDirs)

set(IMP_INSTALLED_PROGRAMS)
foreach(program imp imp-physics imp-generator imp-learner imp-logger)
  if(TARGET ${program})
    install(TARGETS ${program} RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
    list(APPEND IMP_INSTALLED_PROGRAMS ${program})
  endif()
endforeach()
# The arm bridge's programs are installed when they were built (OPTIONAL: a build of the
# services alone still installs).
foreach(program imp-arm-bridge imp-arm-emulator)
  if(TARGET ${program})
    install(TARGETS ${program} RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR} OPTIONAL)
    list(APPEND IMP_INSTALLED_PROGRAMS ${program})
  endif()
endforeach()
message(STATUS "imp: install rules for ${IMP_INSTALLED_PROGRAMS}")

# The discovery server's launcher (it binds the server to one address: docs/deployment.md).
install(PROGRAMS ${PROJECT_SOURCE_DIR}/deploy/discovery-server.sh
        DESTINATION ${CMAKE_INSTALL_BINDIR} RENAME imp-discovery-server)

foreach(dir profiles scenes trajectories experiments)
  install(DIRECTORY ${PROJECT_SOURCE_DIR}/deploy/${dir}/
          DESTINATION ${CMAKE_INSTALL_DATADIR}/imp/${dir}
          FILES_MATCHING PATTERN "*.json" PATTERN "*.xml")
endforeach()

# The units name /usr/local/...; at install time that becomes the prefix in use (so that
# `cmake --install build --prefix /opt/imp` gives units that start /opt/imp/bin/imp-physics).
install(CODE "
  file(GLOB imp_units \"${PROJECT_SOURCE_DIR}/deploy/systemd/*.service\")
  foreach(unit \${imp_units})
    file(READ \${unit} text)
    string(REPLACE \"/usr/local/\" \"\${CMAKE_INSTALL_PREFIX}/\" text \"\${text}\")
    get_filename_component(name \${unit} NAME)
    set(dest \"\$ENV{DESTDIR}\${CMAKE_INSTALL_PREFIX}/lib/systemd/system\")
    file(MAKE_DIRECTORY \${dest})
    message(STATUS \"Installing: \${dest}/\${name}\")
    file(WRITE \"\${dest}/\${name}\" \"\${text}\")
  endforeach()
")
