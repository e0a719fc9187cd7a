# imp::policy — what both the episode workers and the learner need to turn a candidate's
# weights into an impedance and an episode into a value: the network, the policy mapping,
# the objectives and their file format. Below the learner, above the physics library.
add_library(imp_policy
  src/network.cpp
  src/oscillation_estimator.cpp
  src/policy.cpp
  src/policy_file.cpp
  src/policy_episode.cpp
)
add_library(imp::policy ALIAS imp_policy)
target_include_directories(imp_policy PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(imp_policy PUBLIC imp::common imp::physics nlohmann_json::nlohmann_json)
imp_set_warnings(imp_policy)
