# Benchmarks (not tests: nothing here is registered with ctest).
#   physics_bench: our EpisodeRunner vs a bare Bullet btMultiBody loop vs MuJoCo on the
#   paper-config1 arm; see docs/benchmarks.md. callgrind_physics.sh counts instructions.

add_executable(physics_bench
  physics_bench.cpp
  bench_common.cpp
  bare_bullet_loop.cpp
  mujoco_arm.cpp
)
target_link_libraries(physics_bench PRIVATE imp::physics imp::generator PkgConfig::BULLET)
target_compile_definitions(physics_bench PRIVATE IMP_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

find_package(mujoco QUIET)
if(mujoco_FOUND)
  # Debian's libmujoco-dev 2.2.2 lists /usr/include/libqhull_r/ in the target's include
  # directories, which only exists with libqhull-dev; CMake refuses to generate with a missing
  # path. mujoco.h does not need qhull: drop include directories that do not exist.
  get_target_property(_imp_mujoco_inc mujoco::mujoco INTERFACE_INCLUDE_DIRECTORIES)
  set(_imp_mujoco_inc_ok "")
  foreach(_dir IN LISTS _imp_mujoco_inc)
    if(EXISTS "${_dir}")
      list(APPEND _imp_mujoco_inc_ok "${_dir}")
    else()
      message(STATUS "physics_bench: ignoring missing MuJoCo include directory ${_dir}")
    endif()
  endforeach()
  set_target_properties(mujoco::mujoco PROPERTIES INTERFACE_INCLUDE_DIRECTORIES
                                                  "${_imp_mujoco_inc_ok}")
  target_link_libraries(physics_bench PRIVATE mujoco::mujoco)
  target_compile_definitions(physics_bench PRIVATE IMP_HAVE_MUJOCO=1)
  message(STATUS "physics_bench: MuJoCo ${mujoco_VERSION} found")
else()
  message(STATUS "physics_bench: find_package(mujoco) failed, building without the MuJoCo engine")
  target_compile_definitions(physics_bench PRIVATE
    "IMP_MUJOCO_SKIP_REASON=\"find_package(mujoco) failed at configure time (libmujoco-dev?)\"")
endif()
imp_set_warnings(physics_bench)

# The learner's overhead: learning loop vs bare episodes (issue: learner, benchmark e).
add_executable(learner_overhead_bench learner_overhead_bench.cpp)
target_link_libraries(learner_overhead_bench PRIVATE imp::learner)
target_compile_definitions(learner_overhead_bench PRIVATE IMP_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
imp_set_warnings(learner_overhead_bench)

# Optimizer benchmarks: function approximation, De Jong, DHC vs NLopt (docs/optimizer-benchmarks.md).
add_subdirectory(learner)
# Arm bridge: Dynamixel parser throughput and control-loop rate against the emulator.
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/arm_bridge/CMakeLists.txt)
  add_subdirectory(arm_bridge)
endif()

# DDS round trip: a zero-step episode through imp-physics vs a bare ping-pong.
add_executable(dds_round_trip_bench dds_round_trip_bench.cpp)
target_link_libraries(dds_round_trip_bench PRIVATE imp::learner imp::dds imp::idl imp::generator)
target_compile_definitions(dds_round_trip_bench PRIVATE IMP_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                                                        IMP_BINARY_DIR="${PROJECT_BINARY_DIR}")
add_dependencies(dds_round_trip_bench imp-physics)
imp_set_warnings(dds_round_trip_bench)

# A worker that answers at once: the learner's dispatch rate alone (dds_throughput.sh).
add_executable(stub_worker stub_worker.cpp)
target_link_libraries(stub_worker PRIVATE imp::dds imp::idl imp::physics_worker)
imp_set_warnings(stub_worker)

# Recording formats (docs/benchmarks.md, "Recording"): MCAP vs JSON lines on a real
# recording's samples, bytes per episode and writer CPU per message.
add_executable(recording_bench recording_bench.cpp)
target_link_libraries(recording_bench PRIVATE imp::logger CLI11::CLI11)
imp_set_warnings(recording_bench)
