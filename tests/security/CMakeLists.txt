# DDS-Security tests (docs/security.md): the rogue participant and the scripts that attack a
# secured stack with it (tests/integration/scripts/security_*.sh, domains 141-143), and the
# hostile-field test of every topic and service (hostile_fields.sh, domain 193).
add_executable(imp-rogue rogue.cpp rogue_hostile.cpp)
target_link_libraries(imp-rogue PRIVATE imp::dds CLI11::CLI11 nlohmann_json::nlohmann_json)
imp_set_warnings(imp-rogue)

foreach(script IN ITEMS security_rogues hostile_fields)
  add_test(NAME integration.${script}
           COMMAND bash ${PROJECT_SOURCE_DIR}/tests/integration/scripts/${script}.sh
           WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
  set_tests_properties(integration.${script} PROPERTIES
    TIMEOUT 180
    LABELS "integration;security"
    SKIP_RETURN_CODE 77
    PROCESSORS 2
    ENVIRONMENT "IMP_BIN=${PROJECT_BINARY_DIR};IMP_ROGUE=$<TARGET_FILE:imp-rogue>")
endforeach()

imp_add_test(security_unit_test
  SOURCES security_unit_test.cpp
  LIBS imp::dds)
target_include_directories(security_unit_test PRIVATE ${PROJECT_SOURCE_DIR}/services/learner/dds)
