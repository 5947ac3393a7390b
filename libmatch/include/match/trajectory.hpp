// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once

#include <array>
#include <span>
#include <vector>

namespace match::ffw {

/// A rest-to-rest move (docs/FORMATS.md §7, docs/MATH.md §10).
struct TrajectoryOptions {
  double q0 = 0.0;  ///< start [rad]
  double q1 = 1.0;  ///< end [rad]
  /// Maxima of velocity, acceleration, jerk and snap [rad/s^k], all positive (the thesis's).
  std::array<double, 4> limits{1.0, 5.0, 50.0, 1000.0};
  /// Further windows of the last window's length: continuous derivatives up to 3 + this.
  int extra_smoothing = 3;
  double settle_s = 4.5;  ///< how long a run goes on after the move [s]

  /// Throws frf::InputError("", 0, FIELD, REASON) for a limit that is not finite and positive
  /// ("limits[2]: must be positive, got 0"), q0 or q1 not finite, q1 = q0 ("q1: must differ
  /// from q0 (no move)"), extra_smoothing outside 0 … 8, or settle_s negative or not finite.
  void validate() const;
};

/// Realised maxima of |q⁽ᵏ⁾|, k = 1 … 4, over the move.
struct TrajectoryMaxima {
  double velocity = 0.0, acceleration = 0.0, jerk = 0.0, snap = 0.0;
};

/// The step Δq = q1 − q0 convolved with n rectangular windows of lengths
/// T₁ = |Δq|/v_max, T₂ = v_max/a_max, T₃ = a_max/j_max, T₄ = j_max/s_max and extra_smoothing
/// more of length T₄ (docs/MATH.md §10). Where a window is shorter than the sum of the later ones
/// of T₁…T₄ (short moves), it is lengthened to that sum, from the last one up, so every limit
/// holds (windows only lower peaks). q is continuous up to its (n − 1)th derivative and every
/// derivative is analytic:
///
///     q⁽ᵏ⁾(t) = [k = 0] q₀ + Δq / (∏ T_i) · Σ_{S ⊆ {1..n}} (−1)^|S| (t − T_S)₊^(n−k) / (n−k)!
///
/// evaluated without that sum's cancellation: recursively, f_j = B_j * … * B_n (B_i the
/// unit-area box of window i) as D^r f_j(y) = (D^(r−1) f_{j+1}(y) − D^(r−1) f_{j+1}(y − T_j))/T_j,
/// with every branch that leaves the support closed exactly (0 before it; beyond it the
/// derivatives vanish and the antiderivatives are polynomials in the moments of the windows),
/// so no difference of large powers is ever taken, long moves with short windows included.
///
/// ```cpp
/// const match::ffw::Trajectory traj({});  // the thesis's move: 1.5 s, 7 windows
/// std::array<double, 7> d{};
/// traj.evaluate(0.4, d);  // q, q̇, q̈, …, q⁽⁶⁾ at t = 0.4 s
/// ```
class Trajectory {
 public:
  /// Validates the options (throws frf::InputError).
  explicit Trajectory(const TrajectoryOptions& options);

  /// q and its derivatives at t [s]: out[k] = q⁽ᵏ⁾(t) for k < out.size(). q⁽ⁿ⁾ is piecewise
  /// constant (the value just before a breakpoint at it); orders above n are 0.
  /// Before 0 the move rests at q0, after duration() at q1. Cost at most O(2ⁿ · out.size()), far
  /// less where branches leave the support.
  void evaluate(double t, std::span<double> out) const;
  /// q⁽ᵏ⁾(t) alone.
  double derivative(double t, int k) const;

  const std::vector<double>& windows() const { return windows_; }
  /// Σ T_i: the move's length [s].
  double duration() const { return duration_; }
  /// The order of the highest continuous derivative, n − 1.
  int continuous_derivatives() const { return static_cast<int>(windows_.size()) - 1; }
  const TrajectoryOptions& options() const { return options_; }
  /// The realised maxima, on a grid of 20001 points over the move refined by golden-section
  /// search around the largest sample.
  TrajectoryMaxima realised_maxima() const;

 private:
  TrajectoryOptions options_;
  std::vector<double> windows_;
  double duration_ = 0.0;
  static constexpr int kMaxOrders = 16;
  /// moments_[j][i] = E[X_jⁱ], X_j the sum of uniforms on [0, T_j] … [0, T_n] (docs/MATH.md §10).
  std::vector<std::vector<double>> moments_;
  std::vector<double> support_;  ///< L_j = T_j + … + T_n

  void level(std::size_t j, int lo, int count, double y, double* out) const;
};

}  // namespace match::ffw
