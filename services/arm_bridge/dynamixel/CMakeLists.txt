# imp::dynamixel: DYNAMIXEL Protocol 2.0 below the ArmDriver seam (docs/dynamixel-codec.md).
#   codec (pure): crc16, packet (stuffing, builders, decoders), errors, stream_parser
#   I/O: serial_port (termios, termios2/BOTHER), bus (one transaction at a time, SDK timeouts)
#   dynamixel_arm: imp::arm_bridge::ArmDriver over the bus for N XM430-W350 servos
add_library(imp_dynamixel
  src/crc16.cpp
  src/packet.cpp
  src/errors.cpp
  src/stream_parser.cpp
  src/control_table.cpp
  src/serial_port.cpp
  src/serial_baud.cpp
  src/bus.cpp
  src/dynamixel_arm.cpp
)
add_library(imp::dynamixel ALIAS imp_dynamixel)
target_include_directories(imp_dynamixel PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(imp_dynamixel PUBLIC imp::arm_driver)
imp_set_warnings(imp_dynamixel)
