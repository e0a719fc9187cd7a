# Learning problems with a known answer (docs/impedance-matching.md): the optimizers against
# the analytic impedance-matching optimum, and the objective's landscape around it.
imp_add_test(science_test
  SOURCES matching_problem.cpp
          impedance_matching_test.cpp
          partner_body_test.cpp
          non_stationary_test.cpp
          blockwise_test.cpp
          stiffness_change_test.cpp
  LIBS imp::learner)

# The optimizers added for these problems (their tests live with the learner's; built here so
# that this suite owns its targets).
imp_add_test(cmaes_test
  SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/../learner/cmaes_test.cpp
  LIBS imp::learner)
imp_add_test(dhc_restart_test
  SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/../learner/dhc_restart_test.cpp
  LIBS imp::learner)
imp_add_test(restart_optimizer_test
  SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/../learner/restart_optimizer_test.cpp
  LIBS imp::learner)
