// From a trained policy to the firmware's inference-only form (`boogie export`): the actor's
// weights quantised to int16 with a power-of-two scale per row, the activations' scales from
// observations of real rollouts, and the action mapping of the policy's preset. Writes the blob
// the Linux port loads (fw::encode_policy_blob) and a constexpr C++ header for the MCU image.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "boogie/fw/policy_blob.hpp"
#include "boogie/train/policy.hpp"

namespace boogie::train {

/// Observations of `episodes` episodes of the float policy in its preset's environment, seeds
/// seed, seed + 1, ... (every step's; 200 per 10 s episode), run on `threads` threads.
std::vector<std::vector<double>> rollout_observations(const Policy& p, int episodes, std::uint64_t seed, int threads);

/// Quantises `p` with activation scales that hold the largest activation seen on `calibration`
/// (with a margin of 2×). Throws std::invalid_argument for a policy the firmware cannot run (its
/// observation is not the firmware's, or the network does not fit).
fw::QuantisedPolicy quantise_policy(const Policy& p, const std::vector<std::vector<double>>& calibration);

/// The largest |Δaction| between the float network and its fake-quantised copy with `weight_bits`
/// weights and `activation_bits` activations (per-row weight scales, per-layer activation scales
/// as quantise_policy chooses), over `obs`: to compare int16 with int8.
double simulated_max_action_error(const Policy& p, const std::vector<std::vector<double>>& calibration,
                                  const std::vector<std::vector<double>>& obs, int weight_bits, int activation_bits);

/// The largest |Δaction| between the float network and the firmware's int16 inference
/// (core::PolicyNet<int16_t> on `q`) over `obs`.
double max_action_error(const Policy& p, const fw::QuantisedPolicy& q, const std::vector<std::vector<double>>& obs);

/// A C++ header defining `q` as constexpr data in namespace `ns`: kNet (core::NetView<int16_t>)
/// and kMapping (core::ActionMapping). `origin` goes into its first comment.
std::string policy_header(const fw::QuantisedPolicy& q, const std::string& ns, const std::string& origin);

}  // namespace boogie::train
