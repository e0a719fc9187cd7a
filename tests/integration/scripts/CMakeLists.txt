# Integration tests as bash scripts: the real services (imp-generator, imp-physics, imp-learner)
# as processes on DDS (loopback only, a domain of their own per script), compared with the
# embedded run (`imp learn`). Docs: docs/integration-tests.md. Run: ctest -L integration.
# Each script finds the binaries under $IMP_BIN/services/... and exits 77 to skip.
set(IMP_INTEGRATION_SCRIPTS
  distributed_matches_embedded
  kill_worker
  late_worker
  two_learners
  no_leak_on_eth0)

foreach(script IN LISTS IMP_INTEGRATION_SCRIPTS)
  add_test(NAME integration.${script}
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/${script}.sh
           WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
  # PROCESSORS 2: each script runs several services at once, so on a 2-core machine
  # `ctest -j2` runs them one at a time (their DDS domains differ, so they could share one).
  set_tests_properties(integration.${script} PROPERTIES
    TIMEOUT 180
    LABELS integration
    SKIP_RETURN_CODE 77
    PROCESSORS 2
    ENVIRONMENT "IMP_BIN=${PROJECT_BINARY_DIR}")
endforeach()
