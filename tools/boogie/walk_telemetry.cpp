#include "walk_telemetry.hpp"

#include <cmath>

#include "boogie_lcm/bus_stats_t.hpp"
#include "boogie_lcm/commands_t.hpp"
#include "boogie_lcm/joint_states_t.hpp"
#include "boogie_lcm/trunk_state_t.hpp"

namespace boogie::cli {

namespace {

std::int64_t to_utime(double t_s) { return std::llround(t_s * 1e6); }

}  // namespace

void publish_walk(const walk::WalkResult& result, telemetry::LcmLogWriter& log) {
  for (const walk::WalkSample& s : result.trace) {
    const std::int64_t utime = to_utime(s.t_s);
    boogie_lcm::trunk_state_t trunk{};
    trunk.utime = utime;
    for (std::size_t k = 0; k < 3; ++k) {
      trunk.position_m[k] = s.position_m[k];
      trunk.rpy_rad[k] = s.rpy_rad[k];
    }
    for (std::size_t leg = 0; leg < robot::kNumLegs; ++leg) trunk.contact[leg] = s.contact[leg] ? 1 : 0;
    log.publish(telemetry::kTrunkChannel, trunk, utime);

    boogie_lcm::joint_states_t joints{};
    boogie_lcm::commands_t commands{};
    joints.utime = commands.utime = utime;
    for (std::size_t j = 0; j < robot::kNumJoints; ++j) {
      joints.q_rad[j] = s.q_rad[j];
      joints.q_ref_rad[j] = s.q_ref_rad[j];
      commands.tau_Nm[j] = s.tau_Nm[j];
    }
    log.publish(telemetry::kJointsChannel, joints, utime);
    log.publish(telemetry::kCommandsChannel, commands, utime);
  }
  if (!result.summary.bus) return;
  const walk::BusReport& bus = *result.summary.bus;
  const std::int64_t end = to_utime(result.summary.sim_time_s);
  for (const walk::BusReport::Bus& b : bus.buses) {
    boogie_lcm::bus_stats_t stats{};
    stats.utime = end;
    stats.bus = b.name;
    stats.frames = static_cast<std::int64_t>(b.frames);
    stats.load = b.load;
    // E2E figures are the servos' (commands), for every bus together: the per-bus split is not kept.
    stats.crc_errors = bus.command_e2e.crc_errors;
    stats.lost = bus.command_e2e.lost;
    stats.deadline_misses = bus.deadline_misses;
    log.publish(telemetry::kBusChannel, stats, end);
  }
}

}  // namespace boogie::cli
