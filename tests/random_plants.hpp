// SPDX-License-Identifier: GPL-3.0-or-later
// Random two- and three-mass plants and their chirp experiments, for the property tests
// (identify_property_test.cpp, calibration_test.cpp): portable draws, stiffness-proportional
// damping, and the LPM FRF `frfkit estimate` writes for an open-loop chirp log.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <iomanip>
#include <numbers>
#include <random>
#include <sstream>
#include <string>
#include <variant>
#include <vector>

#include <gtest/gtest.h>

#include "chain_truth.hpp"
#include "frf/chain.hpp"
#include "frf/excitation.hpp"
#include "frf/frf.hpp"
#include "frf/hold.hpp"
#include "frf/lpm.hpp"
#include "frf/lti_plant.hpp"
#include "frf/runner.hpp"
#include "frf/state_space.hpp"
#include "match/inverse_model.hpp"
#include "match/params.hpp"
#include "match/pole_refinement.hpp"

namespace frfkit::test {

inline constexpr double kFs = 1000.0;  // [Hz], the CLI's default rate

/// Uniform in [0, 1) from the top 53 bits (the same on every standard library, unlike
/// std::uniform_real_distribution).
inline double uniform(std::mt19937_64& rng) {
  constexpr int kMantissaBits = 53;
  return static_cast<double>(rng() >> (64 - kMantissaBits)) * std::ldexp(1.0, -kMantissaBits);
}
inline double uniform(std::mt19937_64& rng, double lo, double hi) {
  return lo + (hi - lo) * uniform(rng);
}
inline double log_uniform(std::mt19937_64& rng, double lo, double hi) {
  return std::exp(uniform(rng, std::log(lo), std::log(hi)));
}

inline frf::Chain chain_of(const match::InverseModel& m) {
  return std::visit([](const auto& p) { return p.chain(); }, m);
}

inline void true_pairs(const match::InverseModel& m, std::vector<Truth>& zeros,
                       std::vector<Truth>& poles) {
  frfkit::test::chain_pairs(chain_of(m), zeros, poles);
}

/// Stiffness-proportional damping d = βk: every mode of the chain (and of its motor-clamped part,
/// the zeros) then has ζ = βω/2. β puts ζ_c (drawn 0.01…0.1, the lightly damped range) at
/// the geometric mean of the lowest zero and the highest pole, and at most kZetaCap on any mode.
inline double stiffness_damping_factor(std::mt19937_64& rng, const match::InverseModel& undamped) {
  constexpr double kZetaLo = 0.01, kZetaHi = 0.1;
  constexpr double kZetaCap = 0.15;  // the highest mode stays lightly damped
  std::vector<Truth> zeros, poles;
  true_pairs(undamped, zeros, poles);
  const double w_lo = zeros.front().omega, w_hi = poles.back().omega;
  const double zeta_c = log_uniform(rng, kZetaLo, kZetaHi);
  return std::min(2.0 * zeta_c / std::sqrt(w_lo * w_hi), 2.0 * kZetaCap / w_hi);
}

// The ranges: J_m 1e-3…1e-2, J_g and J_l 1e-2…1e-1 kg·m², k 1…50 N·m/rad, all
// log-uniform.
inline constexpr double kJmLo = 1e-3, kJmHi = 1e-2, kJLo = 1e-2, kJHi = 1e-1, kKLo = 1.0,
                        kKHi = 50.0;

inline match::InverseModel draw_plant(std::mt19937_64& rng, bool three) {
  if (!three) {
    match::TwoMassParams p{log_uniform(rng, kJmLo, kJmHi), log_uniform(rng, kJLo, kJHi),
                           log_uniform(rng, kKLo, kKHi), 0.0};
    p.d_g = stiffness_damping_factor(rng, p) * p.k_g;
    return p;
  }
  match::ThreeMassParams p;
  p.J_m = log_uniform(rng, kJmLo, kJmHi);
  p.J_g = log_uniform(rng, kJLo, kJHi);
  p.J_l = log_uniform(rng, kJLo, kJHi);
  p.k_g = log_uniform(rng, kKLo, kKHi);
  p.k_l = log_uniform(rng, kKLo, kKHi);
  const double beta = stiffness_damping_factor(rng, p);
  p.d_g = beta * p.k_g;
  p.d_l = beta * p.k_l;
  return p;
}

/// An open-loop linear chirp experiment.
struct Chirp {
  double f0_hz = 0.0, f1_hz = 0.0, duration_s = 0.0, snr_db = 0.0;
  frf::Hold hold = frf::Hold::foh;
  std::uint64_t noise_seed = 1;
};

/// The FRF `frfkit estimate` would write for the chirp's log on `plant`: LPM on the chirp's band,
/// acc_m over tau_m (output noise at the chirp's SNR), with the log's sample rate and hold and the
/// excited band, refined by the poles of its own lumped fit (match::refine_by_poles) unless
/// `refine` is false (`--lpm-poles none`).
inline frf::Frf chirp_lpm(const match::InverseModel& plant, const Chirp& c, bool refine = true) {
  frf::ChirpOptions chirp;
  chirp.f0_hz = c.f0_hz;
  chirp.f1_hz = c.f1_hz;
  chirp.duration_s = c.duration_s;
  const std::vector<double> tau = frf::chirp(chirp, kFs);
  frf::LtiPlant lti(frf::decoupled_state_space(chain_of(plant)), frf::kChainOutputs,
                    {.sample_rate_hz = kFs, .hold = c.hold});
  frf::RunOptions run;
  run.output_snr_db = c.snr_db;
  run.seed = c.noise_seed;
  const frf::RunResult r = frf::run_experiment(lti, tau, run);
  EXPECT_EQ(r.status, frf::RunResult::Status::ok) << r.message;
  const auto estimate = [&](const std::vector<frf::Mode>& poles) {
    frf::LpmOptions lpm;
    lpm.f0_hz = c.f0_hz;
    lpm.f1_hz = c.f1_hz;
    lpm.poles = poles;
    frf::Frf g = frf::lpm(r.log.column("tau_m"), r.log.column("acc_m"), kFs, lpm);
    g.set_meta("input", "tau_m");
    g.set_meta("output", "acc_m");
    g.set_meta("hold", std::string(frf::to_string(c.hold)));
    std::ostringstream band;
    band << std::setprecision(17) << c.f0_hz << ":" << c.f1_hz;
    g.set_meta("excited_band_hz", band.str());
    g.set_meta("excited_band_from", "excitation metadata");
    return g;
  };
  if (!refine) return estimate({});
  return match::refine_by_poles(estimate({}), estimate).frf;
}

}  // namespace frfkit::test
