// SPDX-License-Identifier: GPL-3.0-or-later
// The weak PD position servo of a closed-loop chirp experiment (frf::RunOptions::servo_kp,
// servo_kd; the `simulate --closed-loop` flags of docs/FORMATS.md §5).
#pragma once

namespace frf {

/// Proportional and derivative gains of the servo: τ = k_p (r − φ_m) − k_d φ̇_m.
struct PdGains {
  double kp = 0.0;  ///< [N·m/rad]
  double kd = 0.0;  ///< [N·m·s/rad]
};

/// What the servo is designed from: given gains, or a bandwidth on the rigid body.
struct PdServoRequest {
  double total_inertia = 0.0;   ///< J_tot [kg·m²] of the rigid body; 0 when unknown (external)
  double bandwidth_hz = 1.0;    ///< f_c of the designed servo, 0 < f_c < fs/2
  double kp = 0.0;              ///< given k_p when > 0, else designed
  double kd = -1.0;             ///< given k_d when ≥ 0, else designed
  double sample_rate_hz = 0.0;  ///< fs [Hz] of the loop
};

/// The damping ratio ζ of the designed servo around the rigid body.
inline constexpr double kPdServoDampingRatio = 0.7;

/// The gains of `request`: the given ones, or a weak PD servo around the rigid body J_tot,
/// k_p = ω_c² J_tot (ω_c = 2π f_c), k_d = 2 ζ √(k_p J_tot), ζ = kPdServoDampingRatio. Throws
/// InputError("", 0, "--servo-kp", …) when J_tot is unknown and a gain is not given, and
/// ("--servo-bandwidth", "must be positive and below fs/2, got F") for a bandwidth to design
/// from outside (0, fs/2).
PdGains pd_servo_gains(const PdServoRequest& request);

}  // namespace frf
