// Parameters of the two-layer CPG, in SI units and double precision; the Cpg converts them once.
#pragma once

#include <cstdint>

#include "boogie/common/robot.hpp"

namespace boogie::core {

/// How the oscillators of the network pull on each other.
enum class Coupling : std::uint8_t {
  /// Thesis eq. 3.9 exactly as printed: f_i = k·Σ_j R(θ_j^i)·[0, (x_j + y_j)/r_j]ᵀ.
  kThesis,
  /// Diffusive coupling in time phase: each partner's state is moved to where oscillator i should
  /// be (partner's time phase minus the wanted lag, mapped back to an angle, partner's radius) and
  /// f_i = k·Σ_j (X_j* − X_i). The intended gait is then an exact solution for any β.
  kTimePhase,
};

struct CpgConfig {
  double alpha_per_s = 300.0;                     ///< α, convergence to the limit cycle
  /// ω_sw; ω_st follows from β (eq. 3.8). Thesis 3.2.4 uses 4π (a 0.5 s tripod) and table 6.2
  /// π; 2π is the default because at 4π the plant's feet land at ≈1 m/s and the robot hops
  /// (docs/ARCHITECTURE.md, "Walking").
  double omega_swing_rad_s = 2.0 * robot::kPi;
  double switch_sharpness = 50.0;                 ///< a in eq. 3.7 [-]
  /// true: the switch of eq. 3.7 reads y/r instead of y, so the swing/stance split does not
  /// depend on the amplitude μ (at μ = 0.2 the printed form is as soft as a = 10 would be).
  bool switch_on_unit_circle = true;
  Coupling coupling = Coupling::kTimePhase;
  /// k of the body layer; 3 locks every gait from random starts within 5.2 s at ω_sw = 2π.
  double body_coupling_per_s = 3.0;
  double limb_coupling_per_s = 3.0;               ///< k of the limb layers
  /// Only for Coupling::kThesis: use θ_4^5 with table 3.1's printed sign (ripple and wave then
  /// cannot lock) instead of the sign consistent with the other six lags.
  bool theta45_as_printed = false;
  /// Time over which β and the lags glide to a newly selected gait [s].
  double gait_transition_s = 1.0;

  /// Every value of thesis 3.2.4 / 3.3.2: ω_sw = 4π, a = 5, k = 0.5, printed coupling, printed
  /// table 3.1.
  static constexpr CpgConfig thesis() {
    CpgConfig c;
    c.omega_swing_rad_s = 4.0 * robot::kPi;
    c.switch_sharpness = 5.0;
    c.switch_on_unit_circle = false;
    c.coupling = Coupling::kThesis;
    c.body_coupling_per_s = 0.5;
    c.limb_coupling_per_s = 0.5;
    c.theta45_as_printed = true;
    return c;
  }
};

}  // namespace boogie::core
