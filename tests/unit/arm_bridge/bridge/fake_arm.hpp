#pragma once
// A fake ArmDriver for the bridge's unit tests: it records every call and returns what the
// test sets. No physics: the test decides what each read() reports.

#include "imp/arm_bridge/arm_driver.hpp"

#include <string>
#include <vector>

namespace imp::arm_bridge::testing {

class FakeArm : public ArmDriver {
 public:
  explicit FakeArm(std::size_t n) : reading_{true, "", std::vector<JointReading>(n)} {}

  std::size_t joints() const override { return reading_.joints.size(); }
  std::string configure(const DriverSetup& s) override {
    setup = s;
    ++configures;
    return configure_error;
  }
  std::string set_torque(bool on) override {
    torque_calls.push_back(on);
    torque = on;
    for (auto& j : reading_.joints) j.torque_enabled = on;
    return "";
  }
  ArmReading read() override {
    ++reads;
    if (fail_reads > 0) {
      --fail_reads;
      return ArmReading{false, "timeout: servo 12 did not answer", {}};
    }
    return reading_;
  }
  std::string write(const std::vector<JointGoal>& goals) override {
    writes.push_back(goals);
    writes_with_torque.push_back(torque);
    return "";
  }

  // What the next reads report.
  JointReading& joint(std::size_t j) { return reading_.joints[j]; }
  int fail_reads = 0;  // this many reads fail, then they succeed again
  std::string configure_error;

  // What the bridge did.
  DriverSetup setup;
  int configures = 0;
  int reads = 0;
  bool torque = false;
  std::vector<bool> torque_calls;
  std::vector<std::vector<JointGoal>> writes;
  std::vector<bool> writes_with_torque;

 private:
  ArmReading reading_;
};

}  // namespace imp::arm_bridge::testing
