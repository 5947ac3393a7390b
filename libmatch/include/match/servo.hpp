// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once

namespace match::ffw {

/// Gains of the P position loop around the PI velocity loop (docs/MATH.md §11, thesis Fig. 3.6).
struct ServoGains {
  double k_p = 0.75;  ///< position gain [1/s]
  double k_v = 1.5;   ///< velocity gain [N·m·s/rad]
  double T_i = 0.25;  ///< integrator reset time [s]

  /// The thesis's set for the 2- and 3-mass plants, Eq. 4.1: (0.75, 1.5, 0.25).
  static ServoGains thesis_lumped() { return {0.75, 1.5, 0.25}; }
  /// The thesis's set for the multi-mass and FEM plants, Eq. 4.2: (0.3, 0.3, 3).
  static ServoGains thesis_multi_mass() { return {0.3, 0.3, 3.0}; }
};

struct ServoOptions {
  ServoGains gains{};
  double sample_rate_hz = 1000.0;  ///< the servo's rate; its torque is held between samples

  /// Throws frf::InputError("", 0, FIELD, REASON) for a gain or rate that is not finite and
  /// positive, e.g. "k_v: must be positive and finite, got 0".
  void validate() const;
  double period_s() const { return 1.0 / sample_rate_hz; }
};

/// What the servo takes at one sample t_k: the motor references, the measurements, and the
/// feed-forward torque.
struct ServoInput {
  double pos_ref = 0.0, vel_ref = 0.0;  ///< φ_m,ref [rad], φ̇_m,ref [rad/s]
  double pos_m = 0.0, vel_m = 0.0;      ///< φ_m [rad], φ̇_m [rad/s]
  double torque_ff = 0.0;               ///< τ_ffw [N·m]
};

/// The sampled servo of docs/MATH.md §11 on the motor side:
///
///     e_v = k_p (φ_m,ref − φ_m) + φ̇_m,ref − φ̇_m,   τ = τ_ffw + k_v (e_v + I/T_i),
///
/// with I = Σ T e_v over the samples so far, this one included (the rectangle rule). step()
/// takes the measurements at t_k and returns the torque to hold over [t_k, t_k + T).
/// Allocation-free; one instance per loop (it holds the integrator).
class Servo {
 public:
  /// Validates the options (throws frf::InputError).
  explicit Servo(const ServoOptions& options);

  double step(const ServoInput& in) {
    const double e_v = k_p_ * (in.pos_ref - in.pos_m) + in.vel_ref - in.vel_m;
    integral_ += period_ * e_v;
    return in.torque_ff + k_v_ * (e_v + integral_ / T_i_);
  }
  void reset() { integral_ = 0.0; }
  /// I, the integrator's sum so far.
  double integral() const { return integral_; }

 private:
  double k_p_, k_v_, T_i_, period_;
  double integral_ = 0.0;
};

}  // namespace match::ffw
