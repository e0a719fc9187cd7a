# The arm hardware bridge (DESIGN.md, "Arm bridge and live mode"), in layers:
#   dynamixel/  imp::dynamixel — Protocol 2.0 codec, serial port, control table, DynamixelArm
#   emulator/   imp-arm-emulator — N servos on a pseudo-terminal, backed by the physics library
#   bridge/     imp::arm_bridge — safety, controllers (servo_pd, host_torque); imp-arm-bridge
#   worker/     imp::arm_bridge_worker — episodes on the arm for learners (--worker)
add_library(imp_arm_driver INTERFACE)
add_library(imp::arm_driver ALIAS imp_arm_driver)
target_include_directories(imp_arm_driver INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/include)

foreach(part dynamixel emulator bridge worker)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${part}/CMakeLists.txt)
    add_subdirectory(${part})
  endif()
endforeach()
