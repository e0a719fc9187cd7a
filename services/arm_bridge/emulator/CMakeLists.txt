# imp-arm-emulator (docs/arm-bridge-emulator.md): XM430-W350 servos on a pseudo-terminal.
#   imp_arm_emulator: the logic (servo model, emulated bus over the physics library, pty server)
#   imp-arm-emulator: thin main (options, signals)
add_library(imp_arm_emulator
  src/servo_model.cpp
  src/emulated_bus.cpp
  src/pseudo_terminal.cpp
  src/emulator_server.cpp
)
add_library(imp::arm_emulator ALIAS imp_arm_emulator)
target_include_directories(imp_arm_emulator PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
find_package(Threads REQUIRED)
target_link_libraries(imp_arm_emulator PUBLIC imp::dynamixel imp::physics Threads::Threads)
imp_set_warnings(imp_arm_emulator)

add_executable(imp-arm-emulator src/main.cpp)
target_link_libraries(imp-arm-emulator PRIVATE imp::arm_emulator imp::common imp::version CLI11::CLI11)
target_compile_definitions(imp-arm-emulator PRIVATE IMP_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
imp_set_warnings(imp-arm-emulator)
