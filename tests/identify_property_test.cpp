// SPDX-License-Identifier: GPL-3.0-or-later
// The identify property (issue): over random two- and three-mass plants, chirp bands, noise, holds
// and models, every model match::match_frf hands out with status ok (what `frfkit identify` writes
// with exit 0) has every parameter within a factor of 2 of its reference; any other result must
// carry a status other than ok. frfkit never hands out an absurd model as ok.
//
// Each case runs an open-loop linear chirp through the plant (frf::run_experiment, output noise at
// the drawn SNR), estimates the FRF by the LPM on the chirp's band with the metadata `frfkit
// estimate` writes (sample rate, hold, excited band), and matches it with the Ceres fit and the
// automatic analysis band, as `frfkit identify` does by default. References:
//  - the model of the plant's own type (two_mass on a two-mass plant, three_mass on a three-mass
//    plant): the true parameters, damping included (the fit models the zoh, so a zoh log does not
//    inflate the fitted damping: the worst damping ratio on zoh cases is printed below);
//  - two_mass on a three-mass plant: the closed form of its lowest true pair in the band
//    (match::closed_form_two_mass of the true zero and pole) for J_m, J_g and k_g, with the DC
//    gain the plant shows in the band: 1/J_tot times (ω_p/ω_z)² of every pair wholly below it
//    (docs/MATH.md §7's product form). With no true pair in the band, the lowest pair's. Its d_g
//    has no true value (a reduced model's damping is what best describes its band) and is
//    printed, not held;
//  - three_mass on a two-mass plant: none, a two-mass plant has one pair and a second one is
//    invented, so status ok is itself a violation.
//
// Measured (24 cases, kSeed, Release, about 27 s): 9 ok, 15 not ok (no_pair_in_band,
// non_collocated, not_converged, diverged). The worst ratio among the ok cases within the factor
// is 1.95 (J_g of case 11, a two_mass model of a three-mass plant on a band starting between p1
// and z2, matched to a zero the features placed below the band); damping of a model of the
// plant's own type is within 1.05 (zoh) and 1.00 (foh; 1.17 before the fit modelled the foh).
// Case 7, a two_mass model of a three-mass plant whose p1 and z2 are close (5.35 and 6.23 Hz),
// zoh, 38 dB, gives d_g 0.167 against 0.047 from the true ζ_z1 (3.5x; the lowest_pair
// damping-only fit on 1.24-5.76 Hz, rms log error 0.45); its J_m, J_g, k_g are within 0.4 %.
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <iomanip>
#include <iostream>
#include <limits>
#include <numbers>
#include <random>
#include <sstream>
#include <string>
#include <utility>
#include <variant>
#include <vector>

#include "chain_truth.hpp"
#include "frf/chain.hpp"
#include "frf/error.hpp"
#include "frf/excitation.hpp"
#include "frf/features.hpp"
#include "frf/frf.hpp"
#include "frf/hold.hpp"
#include "frf/lpm.hpp"
#include "frf/lti_plant.hpp"
#include "frf/runner.hpp"
#include "frf/state_space.hpp"
#include "match/closed_form.hpp"
#include "match/inverse_model.hpp"
#include "match/params.hpp"
#include "match/pipeline.hpp"
#include "random_plants.hpp"

namespace {

using frfkit::test::chain_of;
using frfkit::test::draw_plant;
using frfkit::test::log_uniform;
using frfkit::test::true_pairs;
using frfkit::test::Truth;
using frfkit::test::uniform;
constexpr double kTwoPi = 2.0 * std::numbers::pi;
constexpr double kFs = frfkit::test::kFs;
constexpr std::uint64_t kSeed = 20240611;
constexpr int kCases = 24;
/// The property's tolerance: every parameter within this factor of its reference, either way.
constexpr double kFactor = 2.0;

/// How the chirp's band covers the true pairs.
enum class Band {
  full,       ///< from below the lowest zero to above the highest pole
  upper_cut,  ///< stops below a pole (its pair, and any above, missing)
  lower_cut,  ///< starts above a zero (two-mass: the only pair cut; three-mass: pair 1 missing)
};

const char* name(Band b) {
  return b == Band::full ? "full" : b == Band::upper_cut ? "upper_cut" : "lower_cut";
}

struct Case {
  int index = 0;
  match::InverseModel plant;  ///< the truth (its alternative is the plant's type)
  Band band = Band::full;
  double f0_hz = 0.0, f1_hz = 0.0, duration_s = 0.0, snr_db = 0.0;
  frf::Hold hold = frf::Hold::foh;
  match::ModelType model = match::ModelType::two_mass;
  std::uint64_t noise_seed = 1;
};

bool three_mass_plant(const Case& c) {
  return std::holds_alternative<match::ThreeMassParams>(c.plant);
}

/// A frequency [Hz] drawn log-uniformly in the middle of [lo, hi] (rad/s): between 30 % and 70 %
/// of the way in log, clear of both.
double between(std::mt19937_64& rng, double lo_rad_s, double hi_rad_s) {
  constexpr double kFrom = 0.3, kTo = 0.7;
  const double t = uniform(rng, kFrom, kTo);
  return std::exp((1.0 - t) * std::log(lo_rad_s) + t * std::log(hi_rad_s)) / kTwoPi;
}

void draw_band(std::mt19937_64& rng, Case& c) {
  // Margins of a full band: the chirp starts 2…4× below the lowest zero and ends 1.5…3× above
  // the highest pole, below 0.45 fs (short of Nyquist).
  constexpr double kBelowLo = 2.0, kBelowHi = 4.0, kAboveLo = 1.5, kAboveHi = 3.0;
  constexpr double kMaxF1 = 0.45 * kFs;
  std::vector<Truth> z, p;
  true_pairs(c.plant, z, p);
  const double u = uniform(rng);
  c.band = u < 0.5 ? Band::full : u < 0.75 ? Band::upper_cut : Band::lower_cut;
  c.f0_hz = z.front().omega / kTwoPi / log_uniform(rng, kBelowLo, kBelowHi);
  c.f1_hz = std::min(kMaxF1, p.back().omega / kTwoPi * log_uniform(rng, kAboveLo, kAboveHi));
  const bool three = z.size() == 2;
  if (c.band == Band::upper_cut) {
    // Two-mass: between z and p (the pole missing). Three-mass: between p1 and z2 (pair 2
    // missing) or between z2 and p2 (p2 missing), one or the other.
    if (!three) {
      c.f1_hz = between(rng, z[0].omega, p[0].omega);
    } else if (uniform(rng) < 0.5) {
      c.f1_hz = between(rng, p[0].omega, z[1].omega);
    } else {
      c.f1_hz = between(rng, z[1].omega, p[1].omega);
    }
  } else if (c.band == Band::lower_cut) {
    // Two-mass: between z and p (the zero missing). Three-mass: between p1 and z2 (pair 1
    // missing: a two_mass model then has pair 2 to match, with the DC gain of the band).
    c.f0_hz = three ? between(rng, p[0].omega, z[1].omega) : between(rng, z[0].omega, p[0].omega);
  }
}

std::vector<Case> draw_cases() {
  // A two-mass plant gets the three_mass model (the wrong one) 30 % of the time; a three-mass
  // plant two_mass (a reduced model) half of the time. SNR 20…60 dB, chirps 60…120 s (so that
  // the lines below the lowest zero are 1/75…1/150 Hz apart, LPM padding included).
  constexpr double kWrongModelTwo = 0.3, kReducedThree = 0.5;
  constexpr double kSnrLo = 20.0, kSnrHi = 60.0, kDurationLo = 60.0, kDurationHi = 120.0;
  std::mt19937_64 rng(kSeed);
  std::vector<Case> cases;
  for (int i = 0; i < kCases; ++i) {
    Case c;
    c.index = i;
    const bool three = i % 2 == 1;
    c.plant = draw_plant(rng, three);
    draw_band(rng, c);
    c.duration_s = uniform(rng, kDurationLo, kDurationHi);
    c.snr_db = uniform(rng, kSnrLo, kSnrHi);
    c.hold = uniform(rng) < 0.5 ? frf::Hold::zoh : frf::Hold::foh;
    const bool other = uniform(rng) < (three ? kReducedThree : kWrongModelTwo);
    c.model = three == other ? match::ModelType::two_mass : match::ModelType::three_mass;
    c.noise_seed = rng();
    cases.push_back(c);
  }
  return cases;
}

/// The FRF `frfkit estimate` would write for the case's log (frfkit::test::chirp_lpm).
frf::Frf estimate(const Case& c) {
  return frfkit::test::chirp_lpm(c.plant,
                                 {c.f0_hz, c.f1_hz, c.duration_s, c.snr_db, c.hold, c.noise_seed});
}

/// The closed form of the lowest true pair of a three-mass plant in [f0, f1], with the DC gain the
/// plant shows there (header comment); the lowest pair's when the band holds none.
match::TwoMassParams reduced_reference(const Case& c) {
  std::vector<Truth> z, p;
  true_pairs(c.plant, z, p);
  const double lo = kTwoPi * c.f0_hz, hi = kTwoPi * c.f1_hz;
  double dc_gain = 1.0 / std::get<match::ThreeMassParams>(c.plant).total_inertia();
  std::size_t chosen = 0;
  for (std::size_t i = 0; i < z.size(); ++i) {
    if (z[i].omega >= lo && p[i].omega <= hi) {
      chosen = i;
      break;
    }
    if (p[i].omega < lo) dc_gain *= (p[i].omega / z[i].omega) * (p[i].omega / z[i].omega);
  }
  const match::TwoMassMatch m =
      match::closed_form_two_mass({dc_gain, z[chosen].omega, p[chosen].omega, z[chosen].zeta});
  EXPECT_EQ(m.status, match::MatchStatus::ok) << m.message;
  return m.params;
}

/// Whether `c` matches a two-mass model to a three-mass plant.
bool reduced(const Case& c) { return c.model == match::ModelType::two_mass && three_mass_plant(c); }

/// The parameters a model of type `c.model` is held to, or empty when there are none (three_mass
/// on a two-mass plant: status ok is then a violation by itself).
std::vector<std::pair<std::string, double>> reference(const Case& c) {
  const bool three = three_mass_plant(c);
  if ((c.model == match::ModelType::three_mass) == three) return match::named_parameters(c.plant);
  if (three) return match::named_parameters(reduced_reference(c));
  return {};
}

struct Result {
  bool ok = false;
  double worst_ratio = 0.0;  ///< max over parameters of max(v/r, r/v); NaN or inf for nonsense
  double worst_damping_ratio = 0.0;  ///< the same over d_g, d_l only
  std::string worst_name, line;
};

std::string describe(const Case& c) {
  std::ostringstream s;
  s << std::setprecision(4) << "#" << c.index << " plant ";
  s << (three_mass_plant(c) ? "three_mass" : "two_mass") << " {";
  for (const auto& [n, v] : match::named_parameters(c.plant)) s << " " << n << "=" << v;
  std::vector<Truth> z, p;
  true_pairs(c.plant, z, p);
  s << " } pairs Hz/zeta";
  for (std::size_t i = 0; i < z.size(); ++i) {
    s << " (" << z[i].omega / kTwoPi << "/" << z[i].zeta << ", " << p[i].omega / kTwoPi << "/"
      << p[i].zeta << ")";
  }
  s << " band " << name(c.band) << " " << c.f0_hz << "-" << c.f1_hz << " Hz " << c.duration_s
    << " s, SNR " << c.snr_db << " dB, " << frf::to_string(c.hold) << ", model "
    << match::to_string(c.model);
  return s.str();
}

Result run_case(const Case& c) {
  Result res;
  std::ostringstream s;
  s << describe(c) << " -> ";
  match::MatchOptions o;
  o.model = c.model;
  o.method = match::MatchOptions::Method::ceres;
  match::MatchOutcome r;
  try {
    r = match::match_frf(estimate(c), o);
  } catch (const frf::InputError& e) {  // the CLI's exit 2: no model either
    s << "input error: " << e.what();
    res.line = s.str();
    return res;
  }
  s << match::to_string(r.status);
  if (r.status != match::MatchStatus::ok) {
    s << ": " << r.message;
    res.line = s.str();
    return res;
  }
  res.ok = true;
  const auto want = reference(c);
  const auto got = match::named_parameters(r.fit.model);
  s << std::setprecision(4) << " {";
  for (std::size_t i = 0; i < got.size(); ++i) {
    s << " " << got[i].first << "=" << got[i].second;
    if (i >= want.size()) continue;
    // A reduced model's damping has no true value (as `frfkit demo` says): the fit gives the
    // damping that best describes its band, which near a close second pair is not the closed
    // form's ζ_z1 (case 7 below).
    if (reduced(c) && got[i].first == "d_g") {
      s << " (no true value)";
      continue;
    }
    s << " (ref " << want[i].second << ")";
    double ratio = got[i].second / want[i].second;
    ratio = std::max(ratio, 1.0 / ratio);
    if (!(ratio <= res.worst_ratio)) {  // NaN propagates as the worst
      res.worst_ratio = ratio;
      res.worst_name = got[i].first;
    }
    if (got[i].first.starts_with("d_")) {
      res.worst_damping_ratio = std::max(res.worst_damping_ratio, ratio);
    }
  }
  if (want.empty()) {
    res.worst_ratio = std::numeric_limits<double>::infinity();
    res.worst_name = "(no reference: a three_mass model of a two-mass plant)";
  }
  const match::InverseModel start = c.model == match::ModelType::two_mass
                                        ? match::InverseModel(r.two_mass_start.params)
                                        : match::InverseModel(r.three_mass_start.params);
  s << " } features";
  for (std::size_t i = 0; i < r.features.resonances.size(); ++i) {
    const frf::Section& z = r.features.anti_resonances[i];
    const frf::Section& p = r.features.resonances[i];
    s << " (" << z.freq_hz << "/" << z.zeta << ", " << p.freq_hz << "/" << p.zeta << ")";
  }
  s << " closed form {";
  for (const auto& [n, v] : match::named_parameters(start)) s << " " << n << "=" << v;
  s << " } worst " << res.worst_name << " x" << res.worst_ratio << " band " << r.fit.band_lo_hz
    << "-" << r.fit.band_hi_hz << " Hz; " << r.message;
  if (!r.fit_message.empty()) s << "; fit: " << r.fit_message;
  res.line = s.str();
  return res;
}

TEST(IdentifyProperty, EveryOkModelIsWithinAFactorOfTwoOfItsReference) {
  int within = 0, not_ok = 0, outside = 0;
  double worst = 1.0, worst_zoh_damping = 1.0, worst_foh_damping = 1.0;
  for (const Case& c : draw_cases()) {
    const auto t0 = std::chrono::steady_clock::now();
    const Result r = run_case(c);
    const std::chrono::duration<double> dt = std::chrono::steady_clock::now() - t0;
    std::cout << r.line << " [" << std::setprecision(3) << dt.count() << " s]\n";
    if (!r.ok) {
      ++not_ok;
      continue;
    }
    if (r.worst_ratio <= kFactor) {
      ++within;
      worst = std::max(worst, r.worst_ratio);
      double& d = c.hold == frf::Hold::zoh ? worst_zoh_damping : worst_foh_damping;
      d = std::max(d, r.worst_damping_ratio);
    } else {
      ++outside;
      ADD_FAILURE() << "status ok but " << r.worst_name << " is x" << r.worst_ratio
                    << " off its reference: " << r.line;
    }
  }
  std::cout << "ok within x" << kFactor << ": " << within << ", not ok: " << not_ok
            << ", ok but outside: " << outside << "; worst ratio among ok " << worst
            << " (damping: zoh " << worst_zoh_damping << ", foh " << worst_foh_damping << ")\n";
  EXPECT_EQ(outside, 0);
  // Not a vacuous pass: a third of the cases at least must give a model (12 do, kSeed).
  constexpr int kMinOk = kCases / 3;
  EXPECT_GE(within + outside, kMinOk);
}

}  // namespace
