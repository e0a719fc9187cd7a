# imp::dynamixel tests: codec against every packet of DYNAMIXEL-FACTS.md, stuffing, the
# parser fuzz test (pure, label unit); DynamixelArm against the emulator on a real pty.
imp_add_test(dynamixel_codec_test
  SOURCES codec_packets_test.cpp
          stuffing_test.cpp
          stream_parser_test.cpp
          parser_fuzz_test.cpp
  LIBS imp::dynamixel)

imp_add_test(arm_emulator_test
  SOURCES emulated_bus_test.cpp
          real_arm_scene_test.cpp
  LIBS imp::arm_emulator)

# DynamixelArm against the emulator on a real pseudo-terminal (real time, a few seconds):
# an integration test, so registered like imp_add_test() does but with the label.
add_executable(dynamixel_arm_test dynamixel_arm_test.cpp emulator_program_test.cpp)
target_link_libraries(dynamixel_arm_test PRIVATE imp::dynamixel imp::arm_emulator imp_test_support GTest::gtest_main)
imp_set_warnings(dynamixel_arm_test)
target_compile_definitions(dynamixel_arm_test PRIVATE IMP_EMULATOR_PATH="$<TARGET_FILE:imp-arm-emulator>")
add_dependencies(dynamixel_arm_test imp-arm-emulator)
gtest_discover_tests(dynamixel_arm_test WORKING_DIRECTORY ${PROJECT_SOURCE_DIR}
                     PROPERTIES ENVIRONMENT "IMP_SOURCE_DIR=${PROJECT_SOURCE_DIR}" LABELS integration TIMEOUT 60)
