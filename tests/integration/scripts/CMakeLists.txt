# Integration tests as bash scripts: the real services (imp-generator, imp-physics, imp-learner)
# as processes on DDS (loopback only, a domain of their own per script), compared with the
# embedded run (`imp learn`). Docs: docs/integration-tests.md. Run: ctest -L integration.
# Each script finds the binaries under $IMP_BIN/services/... and exits 77 to skip.
set(IMP_INTEGRATION_SCRIPTS
  distributed_matches_embedded
  population_batches
  long_episodes
  kill_worker
  late_worker
  late_worker_after_generator
  worker_sigterm_handover
  paused_worker
  chaos_workers
  restart_same_id
  logger_first_request
  logger_losses
  two_learners
  independent_runs
  main_job_parallel
  forged_results
  flood_learner_ids
  silent_readers
  log_flood
  no_leak_on_eth0
  mcap_third_party_readers
  mcap_kill9
  mcap_live_topics)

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

# On imp-arm-bridge --worker + imp-arm-emulator on a pty (real time): the swap of issue 8
# item 5, one experiment learnt on imp-physics and then on the emulated arm (about a minute);
# two learners' populations queued on the one hardware worker far past the deadline, nothing
# sent twice (about 25 s).
if(TARGET imp-arm-bridge AND TARGET imp-arm-emulator)
  foreach(script IN ITEMS hardware_swap hardware_queue)
    add_test(NAME integration.${script}
             COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/${script}.sh
             WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
    set_tests_properties(integration.${script} PROPERTIES
      TIMEOUT 120 LABELS integration SKIP_RETURN_CODE 77 PROCESSORS 2
      ENVIRONMENT "IMP_BIN=${PROJECT_BINARY_DIR}")
  endforeach()
endif()

# Issue 10 against the hardware bridge: imp-arm-emulator (pty) + imp-arm-bridge under
# imp-rogue hostile-arm, hostile-fields and hostile-raw, then a legitimate operator (about 32 s).
if(TARGET imp-arm-bridge AND TARGET imp-arm-emulator AND TARGET imp-rogue)
  add_test(NAME integration.arm_bridge_hostile
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/arm_bridge_hostile.sh
           WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
  set_tests_properties(integration.arm_bridge_hostile PROPERTIES
    TIMEOUT 120 LABELS "integration;security" SKIP_RETURN_CODE 77 PROCESSORS 2
    ENVIRONMENT "IMP_BIN=${PROJECT_BINARY_DIR};IMP_ROGUE=$<TARGET_FILE:imp-rogue>")
endif()

# Across hosts (docs/integration-tests.md): network namespaces on a private bridge, UDP only.
# Root only (they skip with exit 77 and the reason otherwise). Each makes a cluster of its own
# (namespace prefix imp<pid>t), so they may run concurrently.
set(IMP_NETNS_SCRIPTS
  netns_distributed
  netns_link_cut
  netns_lossy_link
  netns_up_hosts
  netns_discovery_server
  netns_secure)
foreach(script IN LISTS IMP_NETNS_SCRIPTS)
  add_test(NAME integration.${script}
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/${script}.sh
           WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
  set_tests_properties(integration.${script} PROPERTIES
    TIMEOUT 150
    LABELS "integration;netns"
    SKIP_RETURN_CODE 77
    PROCESSORS 2
    ENVIRONMENT "IMP_BIN=${PROJECT_BINARY_DIR}")
endforeach()
# The same run with unicast discovery peers instead of multicast.
add_test(NAME integration.netns_distributed_peers
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/netns_distributed.sh
         WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
set_tests_properties(integration.netns_distributed_peers PROPERTIES
  TIMEOUT 150
  LABELS "integration;netns"
  SKIP_RETURN_CODE 77
  PROCESSORS 2
  ENVIRONMENT "IMP_BIN=${PROJECT_BINARY_DIR};NETNS_DISCOVERY=peers;IMP_TEST_DOMAIN=25")

# Deployment (docs/deployment.md): imp ps under load, stale shared memory, install to a prefix.
foreach(script IN ITEMS ps_lists_all stale_shm install_prefix)
  add_test(NAME integration.${script}
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/${script}.sh
           WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
  set_tests_properties(integration.${script} PROPERTIES
    TIMEOUT 180
    LABELS "integration;deploy"
    SKIP_RETURN_CODE 77
    PROCESSORS 2
    ENVIRONMENT "IMP_BIN=${PROJECT_BINARY_DIR}")
endforeach()

# The viewer and ROS 2 joint states (docs/viewer.md, docs/ros2.md): imp-physics --role live,
# imp-viewer, Node clients and headless Chromium, imp-logger + imp replay; own domains (61-65). They skip
# (exit 77, saying why) without the Node packages (npm ci in tests/node-viewer) or chromium.
if(TARGET imp-viewer)
  foreach(script IN ITEMS viewer_foxglove_client viewer_page_screenshot viewer_replay ros2_joint_states)
    add_test(NAME integration.${script}
             COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/${script}.sh
             WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
    set_tests_properties(integration.${script} PROPERTIES
      TIMEOUT 120
      LABELS "integration;viewer"
      SKIP_RETURN_CODE 77
      PROCESSORS 2
      ENVIRONMENT "IMP_BIN=${PROJECT_BINARY_DIR}")
  endforeach()
endif()
