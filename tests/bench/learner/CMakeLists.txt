# optimizer_bench: DHC vs NLopt (and L-BFGS with exact gradients) on the paper's function
# approximation and De Jong's F1-F5; see docs/optimizer-benchmarks.md. Not a ctest test.
# NLOPT_LIBRARY / NLOPT_INCLUDE_DIR come from services/learner/CMakeLists.txt (cache).

add_executable(optimizer_bench
  optimizer_bench.cpp
  bench_problems.cpp
  bench_runner.cpp
  bench_plots.cpp
)
target_include_directories(optimizer_bench SYSTEM PRIVATE ${NLOPT_INCLUDE_DIR})
target_link_libraries(optimizer_bench PRIVATE imp::learner ${NLOPT_LIBRARY})
imp_set_warnings(optimizer_bench)

# matching_bench: evaluations to the impedance-matching optimum (docs/optimizer-benchmarks.md).
add_executable(matching_bench
  matching_bench.cpp
  ${PROJECT_SOURCE_DIR}/tests/unit/science/matching_problem.cpp
)
target_compile_definitions(matching_bench PRIVATE IMP_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
target_link_libraries(matching_bench PRIVATE imp::learner)
imp_set_warnings(matching_bench)
