# Arm bridge benchmarks (plain programs, not ctest tests): docs/dynamixel-codec.md.
#   dynamixel_parser_bench: the stream parser on >= 1 million fuzzed packets vs a bare CRC pass
#   dynamixel_loop_bench:   DynamixelArm read()+write() cycles against the emulator on a pty,
#                           1 and 4 Mbps, vs the wire-time limit of DYNAMIXEL-FACTS.md §6.2
add_executable(dynamixel_parser_bench dynamixel_parser_bench.cpp)
target_include_directories(dynamixel_parser_bench PRIVATE ${PROJECT_SOURCE_DIR}/tests/unit/arm_bridge/dynamixel)
target_link_libraries(dynamixel_parser_bench PRIVATE imp::dynamixel)
imp_set_warnings(dynamixel_parser_bench)

add_executable(dynamixel_loop_bench dynamixel_loop_bench.cpp)
target_link_libraries(dynamixel_loop_bench PRIVATE imp::dynamixel imp::arm_emulator)
target_compile_definitions(dynamixel_loop_bench PRIVATE IMP_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
imp_set_warnings(dynamixel_loop_bench)
