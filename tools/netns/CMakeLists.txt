# imp-link-emulator (docs/deployment.md, "The test cluster"): a link with delay and loss in user
# space, for kernels without the netem qdisc; deploy/netns/lib.sh inserts it into a link.
#   imp_link_emulation: options, random numbers, the delay line (no sockets; unit-tested)
#   imp-link-emulator: the AF_PACKET forwarder
add_library(imp_link_emulation link_emulation.cpp)
add_library(imp::link_emulation ALIAS imp_link_emulation)
target_include_directories(imp_link_emulation PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
imp_set_warnings(imp_link_emulation)

add_executable(imp-link-emulator link_emulator.cpp)
target_link_libraries(imp-link-emulator PRIVATE imp::link_emulation)
imp_set_warnings(imp-link-emulator)
