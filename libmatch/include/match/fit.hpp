// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once

#include <complex>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "frf/frf.hpp"
#include "frf/hold.hpp"
#include "match/closed_form.hpp"
#include "match/inverse_model.hpp"
#include "match/params.hpp"

namespace match {

/// How the full-FRF fit is solved (`--method ceres|nlopt`).
enum class FitMethod {
  ceres,  ///< local least squares (Levenberg–Marquardt, analytic Jacobian) from the start
  nlopt,  ///< bounded global search (NLopt), then polished locally
};

std::string_view to_string(FitMethod m);
std::optional<FitMethod> fit_method_from_string(std::string_view name);

/// The full-FRF fit of docs/MATH.md §8: minimise Σ_k w_k |log G_θ(jω_k) − log Ĝ_k|² over
/// log θ, w_k = γ_k²/(1 − min(γ_k², 0.999)) (1 without a coherence column).
struct FitOptions {
  FitMethod method = FitMethod::ceres;
  /// Band [Hz]; 0, 0 takes every line of the FRF. Otherwise within the FRF's lines.
  double band_lo_hz = 0.0, band_hi_hz = 0.0;
  /// The model is evaluated as the sampled-data FRF of the plant discretised with this hold at
  /// `sample_rate_hz` (docs/MATH.md §6: a zoh log inflates apparent damping, a foh log departs
  /// from G(jω) by O((ωT)²), 1.6 % near an anti-resonance of the Appendix C k_g = 65 set at
  /// 1 kHz), or as the continuous G(jω) when `continuous` is set or a foh FRF states no rate.
  /// Taken from the FRF's `hold`, `sample_rate_hz` and `half_sample_removed_s` metadata by
  /// options_for().
  frf::Hold hold = frf::Hold::foh;
  double sample_rate_hz = 0.0;
  /// G(jω) whatever the hold (an FRF that states no sensor but its half-sample delay removed).
  bool continuous = false;
  /// The sensor the FRF was converted from (docs/MATH.md §6.5): 0 the acceleration a runner logs
  /// (with its direct term), 1 a speed, 2 a position sampled under the hold and converted by jω
  /// or (jω)², a zoh one also advanced by half a sample; the sampled-data model is then that of
  /// the sensor, (jω)^r (e^{jωT/2}) times the hold's FRF of G/s^r. From the FRF's
  /// `measured_quantity` (options_for). With `friction` such an FRF is fitted with the continuous
  /// model: the pole −d_m/J_tot near those at 0 costs the partial fractions their digits.
  int sensor_order = 0;
  /// false: only the dampings (d_g, d_l) are fitted, the frequencies and inertias held at
  /// the start (the thesis's damping step, done from data).
  bool fit_all = true;
  /// Extras a real drive needs (`--extras delay,friction`), off by default, both fitted ≥ 0:
  /// a dead time, G·e^{−jωT_d}; and viscous motor friction to ground d_m, which adds
  /// −d_m φ̇_m to the motor's equation (docs/MATH.md §2, §3) and feeds the receptance back:
  /// G_f = G/(1 + d_m G/s) = sN/(sD + d_m N). With it the acceleration FRF no longer tends to
  /// 1/J_tot at low frequency but to s/d_m (0 at DC): velocity settles at τ/d_m, and J_tot is
  /// then seen only above the corner d_m/J_tot. With a zoh hold the delay multiplies the
  /// sampled-data FRF (exact for whole samples).
  bool delay = false;
  bool friction = false;
  /// Ceres: the most Levenberg–Marquardt iterations (NLopt has its own evaluation budgets).
  int max_iterations = 200;

  /// Throws frf::InputError("", 0, FLAG, REASON) for an empty or inverted band, a zoh hold
  /// without a positive sample rate, a sensor order outside 0…2, or max_iterations < 1.
  void validate() const;

  /// The sample period [s] of the sampled-data model, or 0 for the continuous one (continuous,
  /// no rate, or a sensor's FRF with friction).
  double sampled_period_s() const;
};

/// The options a fit of `frf` should use: its hold and sample rate from the metadata.
FitOptions options_for(const frf::Frf& frf, FitOptions base = {});

/// The fit's outcome (docs/FORMATS.md §4's `fit` and `std` objects).
struct FitResult {
  MatchStatus status = MatchStatus::not_converged;
  std::string message;
  InverseModel model;  ///< the parameters found
  /// Standard deviation of each fitted parameter, in docs/FORMATS.md §4's names and order (only the
  /// dampings with fit_all = false), then "delay_s" and "d_m" when those extras are fitted: the
  /// square roots of `covariance`'s diagonal. Empty (with a note in the message; status
  /// unchanged) when the Jacobian is rank deficient at the solution (reciprocal condition of the
  /// column-equilibrated JᵀJ below 1e-14).
  std::vector<std::pair<std::string, double>> std;
  /// The covariance of those parameters, row-major in std's order (docs/MATH.md §8.4): the
  /// sandwich of the weighted residuals at the solution, which holds when neighbouring lines'
  /// errors are correlated (LPM windows, leakage) and when the weights are not exact inverse
  /// variances. Empty with std.
  std::vector<double> covariance;
  double delay_s = 0.0;                         ///< T_d when delay was fitted
  double friction = 0.0;                        ///< d_m [N·m·s/rad] when friction was fitted
  double initial_cost = 0.0, final_cost = 0.0;  ///< ½ Σ w |r|² at the start and the end
  /// Ceres: Levenberg–Marquardt iterations (accepted and rejected steps); NLopt: cost
  /// evaluations of the global and the local stage together.
  int iterations = 0;
  bool converged = false;      ///< the solver's convergence test passed (status ok needs it)
  double rms_log_error = 0.0;  ///< rms |log G_θ − log Ĝ| (unweighted) over the band
  double rms_db = 0.0;         ///< rms magnitude error [dB]
  double rms_deg = 0.0;        ///< rms phase error [degrees]
  double band_lo_hz = 0.0, band_hi_hz = 0.0;  ///< the band used [Hz]
  std::string start = "closed_form";          ///< what the fit started from
};

/// The motor-acceleration FRF of `p` sampled with `hold` at `period_s` (docs/MATH.md §6), at
/// z = e^{jωT} for each ω [rad/s]: the model the fits use for a sampled FRF. By partial fractions
/// (zoh: of G(s)/s, foh: of G(s)/s², docs/MATH.md §6); the same as the acc_m row of
/// frf::frequency_response(frf::discretise(physical_state_space(p.chain()), T, hold), ω). NaN
/// where the poles repeat (a critically damped mode).
/// With `sensor_order` 1 or 2 the FRF of a speed or position sensor converted to acceleration
/// (FitOptions::sensor_order); std::invalid_argument outside 0…2.
std::vector<std::complex<double>> sampled_motor_frf(const TwoMassParams& p,
                                                    std::span<const double> omega_rad_s,
                                                    double period_s, frf::Hold hold,
                                                    int sensor_order = 0);
/// The same for a three-mass model.
std::vector<std::complex<double>> sampled_motor_frf(const ThreeMassParams& p,
                                                    std::span<const double> omega_rad_s,
                                                    double period_s, frf::Hold hold,
                                                    int sensor_order = 0);

/// Fits a two-mass model to `frf` (motor acceleration over torque) from `start`.
///
/// The residuals are r_k = √w_k (log G_θ − log Ĝ_k), real and imaginary (wrapped into
/// (−π, π]) parts, over the lines of the band with w_k > 0 (frf::log_weight), in the variables
/// log θ: Ceres Levenberg–Marquardt with the analytic Jacobian (one residual block for all lines)
/// for the continuous model, with or without extras, and central differences for the sampled
/// one; or, with
/// FitMethod::nlopt, GN_DIRECT_L over a box of a factor 10 around the start in every θ (T_d ≤ half
/// a period of the band's top line, d_m/J_tot ≤ 10 × its lowest ω) and LN_BOBYQA from the better of
/// its best point and the start. A damping that starts at 0 starts at ζ = 0.02 instead (d = 2ζ√(J
/// k), docs/MATH.md §2). Status ok when the solver converged to a finite point; not_converged
/// (message saying why) otherwise. Cost O(K) per evaluation, about 1.5 ms for a three-mass fit on
/// 2000 lines.
///
/// Throws frf::InputError for a malformed FRF ("frf": sizes that disagree, a non-positive
/// frequency, a response that is not finite and non-zero, a coherence outside 0…1, fewer lines
/// with non-zero weight in the band than parameters fitted), a band outside the FRF's lines
/// ("--band"), an invalid start (as start.validate()) and as options.validate().
FitResult fit_two_mass(const frf::Frf& frf, const TwoMassParams& start, const FitOptions& options);

/// Fits a three-mass model likewise.
FitResult fit_three_mass(const frf::Frf& frf, const ThreeMassParams& start,
                         const FitOptions& options);

}  // namespace match
