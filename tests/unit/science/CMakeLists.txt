# Learning problems with a known answer (docs/impedance-matching.md): the optimizers against
# the analytic impedance-matching optimum, and the objective's landscape around it.
imp_add_test(science_test
  SOURCES matching_problem.cpp
          impedance_matching_test.cpp
  LIBS imp::learner)
