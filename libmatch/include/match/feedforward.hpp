// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once

#include <optional>
#include <span>
#include <string_view>
#include <vector>

#include <Eigen/Core>

#include "match/inverse_model.hpp"
#include "match/params.hpp"
#include "match/trajectory.hpp"

namespace match::ffw {

/// How the feed-forward is formed (docs/FORMATS.md §6 `feedforward`).
enum class FeedforwardKind {
  none,    ///< no inverse model: motor reference = link reference, no torque (PID only)
  exact,   ///< docs/MATH.md §9: analytic derivatives, the lags F_g, F_l, F_g' realised exactly
  thesis,  ///< docs/MATH.md §11: every derivative of a model signal followed by Eq. 3.9's smoother
};

std::string_view to_string(FeedforwardKind k);
std::optional<FeedforwardKind> feedforward_kind_from_string(std::string_view name);

/// The §3.6 correction of the inverse model's input (docs/MATH.md §12), from a calibration run:
/// Δ̂(c) = angle_slope · c + angle_offset for the link angle and Δ̂'(c) = speed_slope · ċ for
/// its derivatives, c = φ_l,ref − φ_m,ref the uncompensated model's compliance. The identity
/// correction (all zero) is no compensation.
struct CompensationRelation {
  double angle_slope = 0.0;   ///< dΔ/dc [rad/rad]
  double angle_offset = 0.0;  ///< Δ at c = 0 [rad]
  double speed_slope = 0.0;   ///< dΔ̇/dċ [1]; equal to angle_slope for angle-only compensation

  bool identity() const { return angle_slope == 0.0 && angle_offset == 0.0 && speed_slope == 0.0; }
};

struct FeedforwardOptions {
  FeedforwardKind kind = FeedforwardKind::exact;  ///< which inverse (none: PID only)
  /// Eq. 3.9's ω_c [rad/s] (thesis only): H(s) = (ω_c²/(s + ω_c²))², as printed (docs/MATH.md §11).
  double omega_c = 20.0;
  CompensationRelation compensation{};  ///< docs/MATH.md §12; identity = none

  /// Throws frf::InputError("", 0, "omega_c", …) unless ω_c is finite and positive, or
  /// ("", 0, "compensation", …) for a relation that is not finite or is not the identity with
  /// kind none.
  void validate() const;
};

/// What the inverse model gives at one instant.
struct MotorReference {
  double position = 0.0;         ///< φ_m,ref [rad]
  double velocity = 0.0;         ///< φ̇_m,ref [rad/s]
  double acceleration = 0.0;     ///< φ̈_m,ref [rad/s²]
  double torque = 0.0;           ///< τ_ffw [N·m]
  double compliance = 0.0;       ///< c = φ_l,ref − φ_m,ref of the uncompensated model [rad]
  double compliance_rate = 0.0;  ///< ċ [rad/s]
};

/// The inverse-dynamics feed-forward of a link reference (docs/MATH.md §9, §11, §12).
///
/// Every variant is a cascade of stable first-order lags 1/(d s + k) driven by the reference's
/// analytic derivatives (a lag with d = 0 is the static gain 1/k): exact uses F_g, F_l, F_g'
/// of docs/MATH.md §9; thesis differentiates φ_g and φ_m and passes each derivative through
/// H(s) = (ω_c²/(s + ω_c²))² (thesis Eq. 3.7–3.9, the derivative itself taken exactly, the
/// limit of its Simulink derivative block); a compensation relation (docs/MATH.md §12) runs a
/// second model on φ_l,ref − Δ̂ beside the uncompensated one that gives c (the thesis's "two
/// parallel inverse models", §3.6: no algebraic loop, no sample lag). The cascade is a linear
/// system ż = A z + B Φ(t), Φ = (φ_l, φ̇_l, …, φ_l⁽ⁿ⁾), and Φ is a polynomial between the
/// trajectory's breakpoints, so z is propagated exactly: z = W Φ(t) (the polynomial particular
/// solution) plus e^{A(t − t_i)} h_i, h_i fixed per interval. No numerical differentiation, no
/// integration error. The trajectory must be smooth enough: the exact two-mass inverse needs
/// φ_l⁽⁴⁾ (φ_l⁽⁵⁾ if d_g = 0), the three-mass φ_l⁽⁴⁾…⁽⁶⁾; otherwise the constructor throws.
///
/// ```cpp
/// const match::ffw::Trajectory traj({});
/// const match::ThreeMassParams plant{.J_m = 6e-3, .J_g = 0.03, .J_l = 0.06,
///                                    .k_g = 5, .k_l = 5, .d_g = 0.03, .d_l = 0.03};
/// const match::ffw::Feedforward ff(traj, plant, {});
/// const match::ffw::MotorReference r = ff.evaluate(0.7);  // any t
/// std::vector<match::ffw::MotorReference> held(6000);
/// ff.sample(0.0005, 0.001, held);  // mid-interval torques, 1 kHz
/// ```
///
/// Immutable after construction, so one instance may be shared between threads.
class Feedforward {
 public:
  /// Throws frf::InputError for invalid options or parameters, or a trajectory with too few
  /// continuous derivatives (field "extra_smoothing"). kind none ignores `model`.
  Feedforward(const Trajectory& trajectory, const InverseModel& model,
              const FeedforwardOptions& options);

  /// The reference at t [s], exact; O(m³) for m filter states (a matrix exponential).
  MotorReference evaluate(double t) const;
  /// out[k] = evaluate(t0 + k · period) for a uniform grid, O(m²) per sample. A drive holding
  /// the torque over [t_k, t_k + T) should take it at t_k + T/2 (docs/MATH.md §9).
  void sample(double t0, double period, std::span<MotorReference> out) const;

  /// Number of filter states m.
  Eigen::Index states() const { return A_.rows(); }
  const FeedforwardOptions& options() const { return options_; }

  /// The outputs of a MotorReference: position, velocity, acceleration, torque, c, ċ.
  static constexpr int kOutputs = 6;

 private:
  FeedforwardOptions options_;
  std::vector<double> breaks_;  ///< 0 = b_0 < … < b_N = duration
  int orders_ = 0;              ///< n + 1: Φ = (φ⁽⁰⁾ … φ⁽ⁿ⁾)
  double q0_ = 0.0, q1_ = 0.0;
  /// taylor_[i][k] = φ⁽ᵏ⁾(b_i⁺), interval i = [b_i, b_{i+1}).
  std::vector<Eigen::VectorXd> taylor_;
  std::vector<Eigen::VectorXd> homogeneous_;  ///< h_i, i = 0 … N (the last: after the move)
  Eigen::MatrixXd A_, W_;                     ///< ż = A z + B Φ; particular solution z_p = W Φ
  Eigen::Matrix<double, kOutputs, Eigen::Dynamic> C_, E_;  ///< y = C z + E Φ + constant
  Eigen::Matrix<double, kOutputs, 1> constant_;

  /// homogeneous_ from A_, W_, taylor_ and breaks_ (z continuous, z(0) = 0).
  void homogeneous_solutions();
  /// Index of the interval holding t: −1 before the move, N after it.
  int interval(double t) const;
  /// Φ(t) within interval i (at rest outside).
  void derivatives(int i, double t, Eigen::VectorXd& phi) const;
  MotorReference output(const Eigen::VectorXd& z, const Eigen::VectorXd& phi) const;
};

}  // namespace match::ffw
