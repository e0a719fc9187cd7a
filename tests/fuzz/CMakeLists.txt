# libFuzzer targets over the outside-input parsers, built with clang as a project of its own
# (the main build is gcc; -fsanitize=fuzzer is clang's). run.sh configures it into build-fuzz/
# and runs each target for a bounded time. The sources are the main tree's, compiled here with
# coverage instrumentation, AddressSanitizer and UndefinedBehaviorSanitizer.
cmake_minimum_required(VERSION 3.22)
project(imp_fuzz LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
  message(FATAL_ERROR "tests/fuzz needs clang (libFuzzer): configure with "
                      "-DCMAKE_CXX_COMPILER=clang++ (tests/fuzz/run.sh does)")
endif()
get_filename_component(IMP_ROOT ${CMAKE_CURRENT_SOURCE_DIR}/../.. ABSOLUTE)

find_package(PkgConfig REQUIRED)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(nlohmann_json 3.10 REQUIRED)
find_package(Threads REQUIRED)
pkg_check_modules(BULLET REQUIRED IMPORTED_TARGET bullet-float64)
find_library(NLOPT_LIBRARY nlopt REQUIRED)

set(SANITIZE -fsanitize=address,undefined -fno-sanitize-recover=undefined)
add_compile_options(-g -O1 ${SANITIZE} -fsanitize=fuzzer-no-link)
add_link_options(${SANITIZE})

# --- the JSON readers: common, generator, physics, policy, learner (no DDS) -------------
# The source lists are read from the main build's add_library() calls, so that a file added
# there is compiled here too.
function(imp_library_sources dir library out)
  file(READ ${IMP_ROOT}/${dir}/CMakeLists.txt text)
  string(REGEX MATCH "add_library\\(${library}[ \t\r\n]+([^)]*)\\)" found "${text}")
  if(NOT found)
    message(FATAL_ERROR "no add_library(${library} ...) in ${dir}/CMakeLists.txt")
  endif()
  string(REGEX MATCHALL "[A-Za-z0-9_/.-]+\\.cpp" files "${CMAKE_MATCH_1}")
  set(result)
  foreach(f ${files})
    list(APPEND result ${IMP_ROOT}/${dir}/${f})
  endforeach()
  set(${out} ${${out}} ${result} PARENT_SCOPE)
endfunction()
set(json_sources)
imp_library_sources(common imp_common json_sources)
imp_library_sources(services/generator imp_generator json_sources)
imp_library_sources(services/physics imp_physics json_sources)
imp_library_sources(policy imp_policy json_sources)
imp_library_sources(services/learner imp_learner json_sources)
add_library(imp_fuzz_libs STATIC ${json_sources})
target_include_directories(imp_fuzz_libs PUBLIC
  ${IMP_ROOT}/common/include ${IMP_ROOT}/services/generator/include
  ${IMP_ROOT}/services/physics/include ${IMP_ROOT}/policy/include
  ${IMP_ROOT}/services/learner/include)
target_link_libraries(imp_fuzz_libs PUBLIC Eigen3::Eigen nlohmann_json::nlohmann_json
                                          PkgConfig::BULLET ${NLOPT_LIBRARY} Threads::Threads)

function(imp_fuzz_target name)
  add_executable(${name} ${name}.cpp)
  target_link_options(${name} PRIVATE -fsanitize=fuzzer)
  target_link_libraries(${name} PRIVATE ${ARGN})
endfunction()

imp_fuzz_target(fuzz_json_readers imp_fuzz_libs)

# --- the Dynamixel Protocol 2.0 packet parser ------------------------------------------
set(dxl ${IMP_ROOT}/services/arm_bridge/dynamixel)
add_library(imp_fuzz_dynamixel STATIC ${dxl}/src/crc16.cpp ${dxl}/src/packet.cpp
                                      ${dxl}/src/errors.cpp ${dxl}/src/stream_parser.cpp)
target_include_directories(imp_fuzz_dynamixel PUBLIC ${dxl}/include
                                                     ${IMP_ROOT}/services/arm_bridge/include)
imp_fuzz_target(fuzz_dynamixel_parser imp_fuzz_dynamixel)

# --- the IDL readers: fastddsgen's type support behind imp::dds::GuardedPubSub ----------
find_program(FASTDDSGEN fastddsgen)
find_package(fastcdr QUIET)
find_package(fastrtps 2.9 QUIET)
if(FASTDDSGEN AND fastcdr_FOUND AND fastrtps_FOUND)
  set(gen ${CMAKE_CURRENT_BINARY_DIR}/generated/imp/msg)
  set(idl_sources)
  foreach(name imp live)
    if(EXISTS ${IMP_ROOT}/idl/${name}.idl)
      add_custom_command(
        OUTPUT ${gen}/${name}.cxx ${gen}/${name}PubSubTypes.cxx ${gen}/${name}.h
               ${gen}/${name}PubSubTypes.h
        COMMAND ${CMAKE_COMMAND} -E make_directory ${gen}
        COMMAND ${FASTDDSGEN} -replace -d ${gen} ${IMP_ROOT}/idl/${name}.idl
        COMMAND ${CMAKE_COMMAND} -DFILE=${gen}/${name}.cxx -DIDL=${IMP_ROOT}/idl/${name}.idl
                -P ${IMP_ROOT}/idl/bounded_strings.cmake
        DEPENDS ${IMP_ROOT}/idl/${name}.idl ${IMP_ROOT}/idl/bounded_strings.cmake VERBATIM)
      list(APPEND idl_sources ${gen}/${name}.cxx ${gen}/${name}PubSubTypes.cxx)
    endif()
  endforeach()
  add_library(imp_fuzz_idl STATIC ${idl_sources} ${IMP_ROOT}/common/src/dds/contract_bounds.cpp)
  target_include_directories(imp_fuzz_idl SYSTEM PUBLIC ${CMAKE_CURRENT_BINARY_DIR}/generated
                             ${IMP_ROOT}/idl/include)
  target_include_directories(imp_fuzz_idl PUBLIC ${IMP_ROOT}/common/include)
  target_link_libraries(imp_fuzz_idl PUBLIC fastrtps fastcdr)
  imp_fuzz_target(fuzz_idl_readers imp_fuzz_idl)
else()
  message(STATUS "fuzz_idl_readers: fastddsgen or Fast DDS not found, not built")
endif()
