# imp::dynamixel tests: codec against every packet of DYNAMIXEL-FACTS.md, stuffing, the
# parser fuzz test (pure, label unit); DynamixelArm against the emulator on a real pty.
imp_add_test(dynamixel_codec_test
  SOURCES codec_packets_test.cpp
          stuffing_test.cpp
          stream_parser_test.cpp
          parser_fuzz_test.cpp
  LIBS imp::dynamixel)
set_property(DIRECTORY APPEND PROPERTY LABELS unit)
