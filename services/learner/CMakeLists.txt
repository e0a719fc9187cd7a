find_library(NLOPT_LIBRARY nlopt REQUIRED)
find_path(NLOPT_INCLUDE_DIR nlopt.h REQUIRED)

# Optimizers, experiments and the learning loop.
add_library(imp_learner
  src/optimizer.cpp
  src/dhc.cpp
  src/cmaes.cpp
  src/restart_optimizer.cpp
  src/independent_runs.cpp
  src/nlopt_optimizer.cpp
  src/experiment.cpp
  src/evaluator.cpp
  src/dispatcher.cpp
  src/best_verifier.cpp
  src/run_files.cpp
  src/learning_run.cpp
  src/seed_set.cpp
  src/online_learning.cpp
  src/blockwise.cpp
)
add_library(imp::learner ALIAS imp_learner)
target_include_directories(imp_learner PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_include_directories(imp_learner SYSTEM PRIVATE ${NLOPT_INCLUDE_DIR})
target_link_libraries(imp_learner
  PUBLIC imp::policy imp::common imp::physics imp::generator Eigen3::Eigen
         nlohmann_json::nlohmann_json
  PRIVATE ${NLOPT_LIBRARY} Threads::Threads)
imp_set_warnings(imp_learner)

# The distributed evaluator (DDS glue) and the imp-learner service.
add_library(imp_learner_dds dds/dds_evaluator.cpp)
add_library(imp::learner_dds ALIAS imp_learner_dds)
target_include_directories(imp_learner_dds PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/dds)
target_link_libraries(imp_learner_dds PUBLIC imp::learner imp::dds imp::idl)
imp_set_warnings(imp_learner_dds)

# imp-study: held-out and online-learning studies (docs/non-stationary.md), no DDS.
add_executable(imp-study src/study_main.cpp)
target_link_libraries(imp-study PRIVATE imp::learner imp::version CLI11::CLI11)
imp_set_warnings(imp-study)

add_executable(imp-learner dds/main.cpp)
target_link_libraries(imp-learner PRIVATE imp::learner_dds)
imp_set_warnings(imp-learner)
