// A walk's record as LCM telemetry (telemetry/lcm), sent as the walk goes: per traced tick the
// trunk, the joints, the applied torques and (where the firmware runs in this process) the CPG;
// each policy action as it takes effect; eq. 4.1's reward terms every 50 ms; a commanded walk's
// host command (100 Hz and on every change); at the end each bus's statistics. First of all, the
// world: the terrain and gravity.
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <span>
#include <vector>

#include "boogie/env/env.hpp"
#include "boogie/telemetry/lcm_log.hpp"
#include "boogie/walk/walk.hpp"

namespace boogie::cli {

class WalkTelemetry {
 public:
  /// Where the reward terms come from: worked out here from the trace with the training
  /// environment's weights and step (a walk; the shaping is then unknown: NaN), or given by the
  /// environment itself (an episode of `boogie train` or `boogie eval`).
  enum class Reward : std::uint8_t { kFromTrace, kFromEnv };

  WalkTelemetry(std::vector<telemetry::Publisher*> sinks, Reward reward);

  /// The ground and gravity of the run, once before its first tick.
  void world(const plant::PlantConfig& plant);
  /// One traced tick.
  void sample(const walk::WalkSample& s);
  /// The controller's CPG state, and its policy's action if a new one took effect.
  void control(double t_s, const fw::ControlState& c);
  /// A policy's action `a` (in [-1, 1]) that took effect at `t_s`, and the CPG input it gave.
  void policy_action(double t_s, std::span<const double> a, const core::CpgInput<double>& input);
  /// What a firmware process knows of its joints (targets; the measured angles are the
  /// simulator's: NaN) and the torques it commanded.
  void commands(double t_s, const core::TickOutput<double>& out);
  /// The host's command at a traced tick (every 10 ms, and whenever it changes), with the
  /// firmware's mode and command in force where it runs in this process, and a mission's
  /// waypoint being sought.
  void host(std::int64_t utime, const host::HostCommand& c, const fw::ControlState* firmware,
            const std::optional<std::pair<double, double>>& waypoint);
  /// One environment step ending at `t_s` (Reward::kFromEnv).
  void step(double t_s, const env::StepResult& r);
  /// The bus statistics of the finished walk.
  void finish(const walk::WalkResult& result);

 private:
  template <class Msg>
  void publish(const char* channel, const Msg& msg, std::int64_t utime) {
    for (telemetry::Publisher* p : sinks_) p->publish(channel, msg, utime);
  }

  std::vector<telemetry::Publisher*> sinks_;
  Reward reward_;
  /// Where the trunk was at a traced tick.
  struct Mark {
    double t_s;
    std::array<double, 3> position_m;
  };
  const env::EnvConfig env_ = env::EnvConfig{};  // the training environment: its weights, T_sample and T_s
  std::optional<Mark> start_;                    // the first traced tick
  std::optional<Mark> step_start_;               // the tick the current reward step began at
  std::uint32_t actions_published_ = 0;
  static constexpr std::int64_t kHostPeriod_us = 10000;  // the host's motion frame period
  std::optional<host::HostCommand> last_host_;
  std::optional<std::pair<double, double>> last_waypoint_;
  std::int64_t last_host_utime_ = 0;
};

}  // namespace boogie::cli
