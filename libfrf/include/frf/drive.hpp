// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once

namespace frf {

/// A voltage-commanded DC motor's winding (the `--voltage-drive R,L,K` flag, docs/FORMATS.md §5):
/// L di/dt = u − R i − K ω_m and τ_m = K i (docs/MATH.md §6.4).
struct VoltageDrive {
  double resistance_ohm = 0.0;  ///< R [Ω], > 0
  double inductance_h = 0.0;    ///< L [H], > 0
  double motor_constant = 0.0;  ///< K [N·m/A = V·s/rad], > 0

  /// Throws InputError naming "--voltage-drive" for a value that is not finite and positive,
  /// e.g. "--voltage-drive: R must be positive, got -1".
  void validate() const;
};

/// The winding's current sampled at the plant's rate, stepped alongside the plant (docs/MATH.md
/// §6.3): the voltage u_k is held over [t_k, t_k+1), the motor speed is taken linear over the
/// sample, from ω_k to ω̂_k+1 = 2 ω_k − ω_k−1, and the current ODE is integrated exactly for
/// that, i_k+1 = a i_k + b u_k − c0 ω_k − c1 ω̂_k+1 with a = e^{−RT/L}. The plant is to take the
/// torque K i_k as a first-order hold (the current is continuous). At rest at t_0: i_0 = 0.
///
/// ```cpp
/// frf::VoltageDriveModel drive({.resistance_ohm = 1.0, .inductance_h = 2e-3,
///                               .motor_constant = 0.3}, 1000.0);
/// const double tau0 = drive.torque();  // K i_0, for the plant's sample 0
/// drive.advance(12.0, 0.0);            // u_0 = 12 V, ω_0 = 0: now i_1
/// ```
class VoltageDriveModel {
 public:
  /// Validates `drive`; throws std::invalid_argument unless sample_rate_hz is finite and > 0.
  VoltageDriveModel(const VoltageDrive& drive, double sample_rate_hz);

  double current() const { return i_; }                         ///< i_k [A]
  double torque() const { return drive_.motor_constant * i_; }  ///< K i_k [N·m]

  /// From i_k to i_k+1, given the voltage u_k [V] held over the sample and the plant's motor
  /// speed ω_k [rad/s] at t_k.
  void advance(double voltage, double omega);

  void reset();

 private:
  VoltageDrive drive_;
  double a_ = 0.0;   // e^{−RT/L}
  double b_ = 0.0;   // (1 − a)/R
  double c0_ = 0.0;  // back-EMF weight of ω_k
  double c1_ = 0.0;  // back-EMF weight of ω_k+1
  double i_ = 0.0;
  double omega_prev_ = 0.0;  // ω_k−1
};

}  // namespace frf
