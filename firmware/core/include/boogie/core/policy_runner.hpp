// The policy inside the firmware's tick schedule: every period_ticks (50 at 1 kHz: 20 Hz) it
// takes the observation and starts an inference, computes kPolicyRowsPerTick rows of the network
// per tick, and when the last row is done turns the action into the CPG's input (smoothed, then
// mapped as the training environment does). The CPG keeps its previous input until then.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>

#include "boogie/core/policy_io.hpp"
#include "boogie/core/policy_net.hpp"

namespace boogie::core {

/// Rows of the network per control tick. 16 keeps a tick's share of the inference near 16 rows ×
/// 72 inputs = 1,152 multiply-accumulates; the default policy (64-64-3: 131 rows) then finishes
/// 8 ticks after its observation, 8 ms of the 50 ms period.
inline constexpr std::size_t kPolicyRowsPerTick = 16;

template <class W, Scalar T>
class PolicyRunner {
 public:
  /// `net` must fit() and have observation_size(mapping.space) inputs and action_size outputs
  /// (the loader checks). Until the first action the CPG input is the mapping's a = 0.
  PolicyRunner(const NetView<W>& net, const ActionMapping& mapping)
      : net_(net), map_(ActionMap<T>::from(mapping)), period_(mapping.period_ticks == 0 ? 1 : mapping.period_ticks),
        actions_(action_size(mapping.space)) {
    input_ = map_.to_cpg_input(smoothed_.data());
  }

  /// Tick `tick` of the schedule, on this tick's sensors and the host's command in force; returns
  /// the CPG input in force.
  const CpgInput<T>& tick(std::uint32_t tick, const JointSensors<T>& joints, const BodySensors<T>& body, const MotionCommand<T>& command = {}) {
    if (tick % period_ == 0) {  // a new observation (an unfinished inference would be dropped: 131 rows take 9 of the 50 ticks)
      std::array<T, kMaxObservation> obs{};
      observe(joints, body, map_.space, previous_.data(), obs.data(), command);
      std::array<float, kMaxObservation> obs_f{};
      for (std::size_t i = 0; i < obs.size(); ++i) obs_f[i] = static_cast<float>(obs[i]);
      net_.begin(obs_f.data());
      running_ = true;
      ++inferences_;
    }
    if (running_ && net_.run(kPolicyRowsPerTick)) {
      running_ = false;
      const auto& a = net_.output();
      for (std::size_t i = 0; i < actions_; ++i) {
        previous_[i] = static_cast<T>(a[i]);
        smoothed_[i] += map_.smoothing * (previous_[i] - smoothed_[i]);
      }
      input_ = map_.to_cpg_input(smoothed_.data());
      ++actions_done_;
    }
    return input_;
  }

  const CpgInput<T>& input() const { return input_; }
  /// The latest action, as the network gave it (before smoothing).
  const std::array<T, kMaxPolicyActions>& action() const { return previous_; }
  std::uint32_t inferences() const { return inferences_; }
  /// Actions that have taken effect so far (an inference's result arrives some ticks after it began).
  std::uint32_t actions_done() const { return actions_done_; }
  std::size_t action_count() const { return actions_; }

 private:
  PolicyNet<W> net_;
  ActionMap<T> map_;
  std::uint16_t period_;
  std::size_t actions_;
  std::array<T, kMaxPolicyActions> previous_{};
  std::array<T, kMaxPolicyActions> smoothed_{};
  CpgInput<T> input_{};
  bool running_ = false;
  std::uint32_t inferences_ = 0;
  std::uint32_t actions_done_ = 0;
};

}  // namespace boogie::core
