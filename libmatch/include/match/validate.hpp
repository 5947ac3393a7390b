// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once

#include <cstddef>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "frf/state_space.hpp"
#include "match/feedforward.hpp"
#include "match/servo.hpp"
#include "match/trajectory.hpp"

namespace match::ffw {

/// The §3.6 compensation of a validation run (docs/MATH.md §12; docs/FORMATS.md §6 `compensation`).
enum class CompensationMode {
  none,
  angle,  ///< Δ = φ_l,real − φ_l,ref fitted against c: Δ̂ = α c + β on the angle and α ċ
          ///< on its derivatives
  angle_speed,  ///< as angle, and Δ̇ fitted against ċ separately: γ ċ on the derivatives
};

std::string_view to_string(CompensationMode m);
std::optional<CompensationMode> compensation_mode_from_string(std::string_view name);

/// docs/FORMATS.md §6 `status`.
enum class ValidationStatus {
  ok,
  unstable,  ///< a state left 1e3 × its nominal bound or is not finite; see reason
};

std::string_view to_string(ValidationStatus s);
std::optional<ValidationStatus> validation_status_from_string(std::string_view name);

/// What `frfkit validate` runs (docs/FORMATS.md §5–§7).
struct ValidationOptions {
  /// none is PID only (no inverse model needed); exact and thesis need one (docs/MATH.md §9, §11).
  FeedforwardKind feedforward = FeedforwardKind::exact;
  double omega_c = 20.0;  ///< the thesis variant's Eq. 3.9 smoother [rad/s]
  CompensationMode compensation = CompensationMode::none;  ///< docs/MATH.md §12
  ServoOptions servo{};            ///< gains and rate (default 1000 Hz, the 2-/3-mass set)
  TrajectoryOptions trajectory{};  ///< default: the thesis's move, 6 s in all (docs/FORMATS.md §7)
  bool record = false;             ///< keep the time series in the result

  /// Throws frf::InputError naming the field (the servo's, the trajectory's, "omega_c",
  /// "compensation": "needs an inverse model (feedforward none)").
  void validate() const;
};

/// Max or rms of |link reference − measured link| (docs/FORMATS.md §6).
struct TrackingErrors {
  double angle_rad = 0.0;
  double speed_rad_s = 0.0;
  double acceleration_rad_s2 = 0.0;
};

/// The run sample by sample, at t_k = k T (the torque is the one held from t_k).
struct ValidationSeries {
  std::vector<double> t;                 ///< [s]
  std::vector<double> pos_l_ref, pos_l;  ///< link angle [rad]
  std::vector<double> vel_l_ref, vel_l;  ///< link speed [rad/s]
  std::vector<double> acc_l_ref, acc_l;  ///< link acceleration [rad/s²]
  std::vector<double> pos_m_ref, pos_m;  ///< motor angle [rad]
  std::vector<double> tau_ff, tau_m;     ///< feed-forward and total torque [N·m]
};

/// docs/FORMATS.md §6's fields.
struct ValidationResult {
  ValidationStatus status = ValidationStatus::ok;
  std::string reason;                   ///< why the run was stopped (unstable), else empty
  TrackingErrors max_error, rms_error;  ///< over the whole run; zero when unstable
  double sample_rate_hz = 0.0;
  double duration_s = 0.0;  ///< move + settle_s
  std::size_t samples = 0;  ///< samples run (fewer than planned when stopped)
  /// The fitted relation of the compensated run (identity without compensation).
  CompensationRelation relation{};
  ValidationSeries series;  ///< with options.record; up to the stop when unstable
};

/// A closed-loop tracking run (thesis Table 4.1 conditions; docs/MATH.md §9, §11, §12).
///
/// `plant` is a continuous LTI plant from the motor torque with output rows pos_m, vel_m,
/// acc_m, pos_l first (frf::kChainOutputs, e.g. frf::decoupled_state_space(chain)); the link
/// speed and acceleration rows are derived as C_l A x + C_l B u and C_l A² x + C_l A B u. It is
/// discretised exactly with a zoh at the servo rate. At each t_k = k T the servo measures φ_m,
/// φ̇_m and its torque, feed-forward included, is held over [t_k, t_k + T); the feed-forward
/// torque is the inverse model's at t_k + T/2 and the servo references φ_m,ref, φ̇_m,ref its
/// values at t_k (docs/MATH.md §9). Errors are taken at the samples.
///
/// Stability: the nominal bound of each state is the larger of its largest magnitudes in two
/// open-loop runs of the plant, one driven by the rigid-body torque J_m q̈(t) (J_m = 1/D of the
/// acc_m row; floored at 1e-9 of the largest such bound), one by the run's own feed-forward
/// torque; the run stops with status unstable as soon as a state exceeds 1e3 times its bound
/// or is not finite.
///
/// Compensation (docs/MATH.md §12): a calibration run without it records Δ = φ_l − φ_l,ref and
/// c = φ_l,ref − φ_m,ref (and Δ̇, ċ) at the samples, fits Δ = α c + β (and Δ̇ = γ ċ for
/// angle_speed; γ = α for angle) by least squares, and the reported run feeds the corrected
/// reference into the inverse model (match::ffw::Feedforward, CompensationRelation).
///
/// ```cpp
/// const match::ThreeMassParams truth{.J_m = 6e-3, .J_g = 0.03, .J_l = 0.06,
///                                    .k_g = 5, .k_l = 5, .d_g = 0.03, .d_l = 0.03};
/// const match::TwoMassParams two_mass{.J_m = 6e-3, .J_g = 0.09, .k_g = 2.9, .d_g = 0.03};
/// const frf::StateSpace plant = frf::decoupled_state_space(truth.chain());
/// const match::ffw::ValidationResult r = match::ffw::validate_tracking(plant, two_mass, {});
/// const double angle_rad = r.max_error.angle_rad;  // when r.status is ValidationStatus::ok
/// ```
///
/// Throws frf::InputError for invalid options or inverse parameters, a missing inverse with a
/// feed-forward, or a plant without the four output rows or without a positive acc_m
/// feed-through; std::invalid_argument for inconsistent dimensions. Thread safe (no shared
/// state); cost O(samples · n²) for n plant states, twice with compensation.
ValidationResult validate_tracking(const frf::StateSpace& plant,
                                   const std::optional<InverseModel>& inverse,
                                   const ValidationOptions& options);

/// A plant discretised at the servo's rate (zoh, with the rows a run reads) and the held torques
/// of its rigid-body nominal run (docs/FORMATS.md §6), whose state bounds a run steps as far as
/// its instability test needs them: what every run of that plant on one trajectory and servo
/// rate shares, whatever the inverse.
struct SampledPlant {
  frf::DiscreteStateSpace d;
  std::vector<double> nominal_torque;
};

/// validate_tracking of one inverse model and one set of options, made ready for many plants:
/// the trajectory and the feed-forward are sampled once, when it is made (the prediction of
/// docs/MATH.md §14 runs each candidate inverse on 200 drawn plants). run(plant) gives what
/// validate_tracking(plant, inverse, options) gives, to the bit; sample(plant) can be shared by
/// the runs of every TrackingRun with the same trajectory and servo rate. Throws
/// frf::InputError as validate_tracking does: the options and the inverse when made, the plant
/// in sample().
class TrackingRun {
 public:
  TrackingRun(const std::optional<InverseModel>& inverse, const ValidationOptions& options);

  SampledPlant sample(const frf::StateSpace& plant) const;
  ValidationResult run(const SampledPlant& plant) const;
  ValidationResult run(const frf::StateSpace& plant) const { return run(sample(plant)); }
  /// run(plant)'s status and max angle error, the same to the bit, and nothing else (the other
  /// errors 0): without compensation the run stops once the settled loop's bounds say that no
  /// later sample can change them (docs/MATH.md §14), which identify's prediction reads.
  ValidationResult run_for_max_angle(const SampledPlant& plant) const;

 private:
  ValidationOptions options_;
  InverseModel model_;
  Trajectory trajectory_;
  /// The references on the servo's grid: the motor's at the sample and mid-interval, the link's
  /// at the sample and mid-interval.
  std::vector<MotorReference> at_sample_, mid_, link_, link_mid_;
  std::size_t settled_from_ = 0;  ///< the first sample from which the references stay put
};

}  // namespace match::ffw
