#include "boogie/fw/control.hpp"

#include "boogie/common/kinematics.hpp"

namespace boogie::fw {

double validation_hip_height_m() {
  const auto pts = kinematics::leg_points<double>(0, 0.0, 0.0, -0.5 * robot::kPi);
  return -pts.foot.z + robot::kFootRadius_m;
}

core::ControlLaw<double> control_law(const ControlSpec& spec) {
  if (spec.controller == ControllerKind::kValidation) return {spec.control, core::ValidationGaitSpec{validation_hip_height_m()}};
  if (spec.policy) return {spec.control, spec.gait, spec.policy->view(), spec.policy->mapping};
  core::CpgInput<double> input{spec.mu, {}};
  const double theta =
      spec.theta_hk_rad.value_or(core::aligned_theta_hk_rad(core::gait_pattern(spec.gait).duty_factor, spec.control.step.lift_fraction));
  for (double& t : input.theta_hk_rad) t = theta;
  return {spec.control, spec.gait, input};
}

ControlState control_state(const core::ControlLaw<double>& law) {
  ControlState c;
  c.mode = law.modes().mode();
  c.command = law.modes().command();
  const core::Controller<double>* cpg = law.cpg();
  if (cpg == nullptr) return c;
  c.cpg = true;
  const auto& osc = cpg->cpg().states();
  for (std::size_t i = 0; i < robot::kNumJoints; ++i) {
    c.x[i] = osc[i].x;
    c.y[i] = osc[i].y;
  }
  c.input = law.input();
  c.duty_factor = cpg->cpg().duty_factor();
  if (const auto* policy = law.policy()) {
    c.actions_done = policy->actions_done();
    c.action_size = policy->action_count();
    c.action = policy->action();
  }
  return c;
}

}  // namespace boogie::fw
