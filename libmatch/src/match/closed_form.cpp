// SPDX-License-Identifier: GPL-3.0-or-later
#include "match/closed_form.hpp"

#include <array>
#include <cmath>
#include <string>
#include <utility>

#include "common/enum_names.hpp"
#include "common/text.hpp"

namespace match {
namespace {

constexpr double kTwoPi = 6.283185307179586;

using frf::num;

std::string hz(double omega) {
  std::string out = num(omega / kTwoPi);
  out += " Hz";
  return out;
}

bool finite_positive(double v) { return std::isfinite(v) && v > 0.0; }

constexpr frfkit::EnumNames<MatchStatus, 8> kStatusNames{
    {{{MatchStatus::ok, "ok"},
      {MatchStatus::no_pair_in_band, "no_pair_in_band"},
      {MatchStatus::non_collocated, "non_collocated"},
      {MatchStatus::not_interlacing, "not_interlacing"},
      {MatchStatus::no_positive_solution, "no_positive_solution"},
      {MatchStatus::diverged, "diverged"},
      {MatchStatus::not_converged, "not_converged"},
      {MatchStatus::poor_fit, "poor_fit"}}}};

constexpr frfkit::EnumNames<Strategy, 3> kStrategyNames{
    {{{Strategy::lowest_pair, "lowest_pair"},
      {Strategy::terminal_pair, "terminal_pair"},
      {Strategy::highest_pair, "highest_pair"}}}};

}  // namespace

std::string_view to_string(MatchStatus s) { return kStatusNames.name(s); }

std::optional<MatchStatus> match_status_from_string(std::string_view name) {
  return kStatusNames.value(name);
}

std::string_view to_string(Strategy s) { return kStrategyNames.name(s); }

std::optional<Strategy> strategy_from_string(std::string_view name) {
  return kStrategyNames.value(name);
}

namespace {

/// Whether 1/dc_gain is a total inertia; else `m` says why not (no_positive_solution).
template <class Match>
bool has_total_inertia(double dc_gain, Match& m) {
  if (finite_positive(dc_gain)) return true;
  m.status = MatchStatus::no_positive_solution;
  m.message = "the DC gain " + num(dc_gain) + " is not positive: no total inertia";
  return false;
}

}  // namespace

TwoMassMatch closed_form_two_mass(const TwoMassPair& pair) {
  const auto [dc_gain, omega_z, omega_p, zeta_z] = pair;
  TwoMassMatch m;
  m.dc_gain = dc_gain;
  m.omega_z = omega_z;
  m.omega_p = omega_p;
  if (!has_total_inertia(dc_gain, m)) return m;
  if (!(finite_positive(omega_z) && omega_z < omega_p && std::isfinite(omega_p))) {
    m.status = MatchStatus::not_interlacing;
    m.message = "the anti-resonance " + hz(omega_z) + " must lie below the resonance " +
                hz(omega_p) + " (a collocated two-mass FRF has 0 < ω_z < ω_p)";
    return m;
  }
  // docs/MATH.md §8.
  const double J_tot = 1.0 / dc_gain;
  TwoMassParams& p = m.params;
  p.J_m = J_tot * (omega_z * omega_z) / (omega_p * omega_p);
  p.J_g = J_tot - p.J_m;
  p.k_g = p.J_g * omega_z * omega_z;
  // ζ_z = d_g / (2 √(J_g k_g)) (docs/MATH.md §2).
  p.d_g = 2.0 * std::max(zeta_z, 0.0) * std::sqrt(p.J_g * p.k_g);
  m.status = MatchStatus::ok;
  m.message = "two_mass from the pair " + hz(omega_z) + " / " + hz(omega_p);
  return m;
}

ThreeMassMatch closed_form_three_mass(const ThreeMassPairs& pairs) {
  const auto [dc_gain, omega_z1, omega_z2, omega_p1, omega_p2] = pairs;
  ThreeMassMatch m;
  m.dc_gain = dc_gain;
  m.omega_z1 = omega_z1;
  m.omega_z2 = omega_z2;
  m.omega_p1 = omega_p1;
  m.omega_p2 = omega_p2;
  if (!has_total_inertia(dc_gain, m)) return m;
  if (!(finite_positive(omega_z1) && omega_z1 < omega_p1 && omega_p1 < omega_z2 &&
        omega_z2 < omega_p2 && std::isfinite(omega_p2))) {
    m.status = MatchStatus::not_interlacing;
    m.message = "the pairs " + hz(omega_z1) + " / " + hz(omega_p1) + " and " + hz(omega_z2) +
                " / " + hz(omega_p2) + " do not interlace (ω_z1 < ω_p1 < ω_z2 < ω_p2)";
    return m;
  }
  // docs/MATH.md §8 (with §3's a₁, a₀, b₁, b₀).
  const double J_tot = 1.0 / dc_gain;
  const double z1 = omega_z1 * omega_z1;
  const double z2 = omega_z2 * omega_z2;
  const double p1 = omega_p1 * omega_p1;
  const double p2 = omega_p2 * omega_p2;
  const double a1 = z1 + z2;
  const double a0 = z1 * z2;
  const double b1 = p1 + p2;
  const double b0 = p1 * p2;
  ThreeMassParams& p = m.params;
  p.J_m = J_tot * a0 / b0;
  p.k_g = p.J_m * (b1 - a1);
  p.J_g = p.k_g / (a1 - a0 * (J_tot - p.J_m) / p.k_g);
  p.J_l = J_tot - p.J_m - p.J_g;
  p.k_l = a0 * p.J_g * p.J_l / p.k_g;
  const std::array<std::pair<double, const char*>, 5> values{
      {{p.J_m, "J_m"}, {p.k_g, "k_g"}, {p.J_g, "J_g"}, {p.J_l, "J_l"}, {p.k_l, "k_l"}}};
  for (const auto& [v, name] : values) {
    if (!finite_positive(v)) {
      m.status = MatchStatus::no_positive_solution;
      m.message = std::string("no positive three-mass solution: ") + name + " = " + num(v) +
                  " from the pairs " + hz(omega_z1) + " / " + hz(omega_p1) + " and " +
                  hz(omega_z2) + " / " + hz(omega_p2);
      return m;
    }
  }
  m.status = MatchStatus::ok;
  m.message = "three_mass from the pairs " + hz(omega_z1) + " / " + hz(omega_p1) + " and " +
              hz(omega_z2) + " / " + hz(omega_p2);
  return m;
}

TwoMassMatch appendix_e1(const TwoMassPair& pair, const AppendixE1Options& options) {
  const double dc_gain = pair.dc_gain, omega_z = pair.omega_z, omega_p = pair.omega_p;
  TwoMassMatch m =
      closed_form_two_mass({.dc_gain = dc_gain, .omega_z = omega_z, .omega_p = omega_p});
  if (m.status != MatchStatus::ok) return m;
  const double J_tot = 1.0 / dc_gain;
  const double wz2 = omega_z * omega_z;
  const double wp2 = omega_p * omega_p;
  const double r = wz2 / (wp2 - wz2);
  double J_m = options.start_J_m > 0.0 ? options.start_J_m : J_tot / 2.0;
  for (int it = 1; it <= options.max_iterations; ++it) {
    // The thesis's steps, literally.
    const double J_g = J_tot - J_m;
    const double k_g = J_g * wz2;
    const double next = k_g / (wp2 - k_g / J_g);
    m.iterations = it;
    if (!(next > 0.0 && next < J_tot) || !std::isfinite(next)) {
      m.status = MatchStatus::diverged;
      m.message = "Appendix E.1 diverged at iteration " + std::to_string(it) +
                  " (J_m = " + num(next) +
                  " left (0, J_tot)): it converges only when ω_p² > 2ω_z² " +
                  "(J_g > J_m); here r = ω_z²/(ω_p² − ω_z²) = " + num(r);
      return m;
    }
    const bool done = std::abs(next - J_m) <= options.tolerance * next;
    J_m = next;
    if (done) {
      m.params.J_m = J_m;
      m.params.J_g = J_tot - J_m;
      m.params.k_g = m.params.J_g * wz2;
      m.params.d_g = 0.0;
      m.message = "two_mass by Appendix E.1 in " + std::to_string(it) +
                  " iterations from the pair " + hz(omega_z) + " / " + hz(omega_p);
      return m;
    }
  }
  m.status = r >= 1.0 ? MatchStatus::diverged : MatchStatus::not_converged;
  m.message = std::string("Appendix E.1 ") + (r >= 1.0 ? "does not converge" : "did not converge") +
              " in " + std::to_string(options.max_iterations) +
              " iterations: its contraction factor r = ω_z²/(ω_p² − ω_z²) = " + num(r) +
              (r >= 1.0 ? " is not below 1 (J_g ≤ J_m, docs/MATH.md §8)" : "");
  return m;
}

/// Whether `features` are of a non-collocated FRF with unequal counts (docs/MATH.md §7.2); `m`
/// then says so (non_collocated). Equal counts that do not interlace go to the closed form,
/// which reports not_interlacing.
template <class Match>
bool refuse_non_collocated(const frf::Features& features, const char* model, Match& m) {
  if (features.status != frf::Features::Status::ok || features.collocated ||
      features.anti_resonances.size() == features.resonances.size()) {
    return false;
  }
  m.status = MatchStatus::non_collocated;
  m.message =
      "non-collocated FRF (collocated: false): " + std::to_string(features.anti_resonances.size()) +
      " anti-resonances and " + std::to_string(features.resonances.size()) + " resonances; a " +
      model +
      " inverse model is matched to the motor-side (collocated) FRF tau_m -> acc_m, "
      "whose anti-resonances and resonances interlace";
  return true;
}

/// Appends the collocated flag to a not_interlacing message of non-collocated features.
template <class Match>
void name_non_collocated(const frf::Features& features, Match& m) {
  if (!features.collocated && m.status == MatchStatus::not_interlacing) {
    m.message += " (non-collocated FRF, collocated: false)";
  }
}

TwoMassMatch match_two_mass(const frf::Features& features, Strategy strategy) {
  if (TwoMassMatch m; refuse_non_collocated(features, "two_mass", m)) return m;
  const auto n = features.anti_resonances.size();
  if (features.status != frf::Features::Status::ok || n == 0 || features.resonances.size() != n) {
    TwoMassMatch m;
    m.status = MatchStatus::no_pair_in_band;
    m.message = "no anti-resonance/resonance pair to match" +
                (features.message.empty() ? std::string() : ": " + features.message);
    return m;
  }
  const frf::Section& z = strategy == Strategy::highest_pair ? features.anti_resonances[n - 1]
                                                             : features.anti_resonances[0];
  const frf::Section& p =
      strategy == Strategy::lowest_pair ? features.resonances[0] : features.resonances[n - 1];
  TwoMassMatch m = closed_form_two_mass({.dc_gain = features.dc_gain,
                                         .omega_z = z.omega_rad_s,
                                         .omega_p = p.omega_rad_s,
                                         .zeta_z = z.zeta});
  if (m.status == MatchStatus::ok) m.message += " (" + std::string(to_string(strategy)) + ")";
  name_non_collocated(features, m);
  return m;
}

ThreeMassMatch match_three_mass(const frf::Features& features) {
  if (ThreeMassMatch m; refuse_non_collocated(features, "three_mass", m)) return m;
  if (features.status != frf::Features::Status::ok || features.anti_resonances.size() < 2 ||
      features.resonances.size() < 2) {
    ThreeMassMatch m;
    m.status = MatchStatus::no_pair_in_band;
    m.message =
        "a three_mass match needs two anti-resonance/resonance pairs; the features hold " +
        std::to_string(std::min(features.anti_resonances.size(), features.resonances.size()));
    return m;
  }
  ThreeMassMatch m = closed_form_three_mass({.dc_gain = features.dc_gain,
                                             .omega_z1 = features.anti_resonances[0].omega_rad_s,
                                             .omega_z2 = features.anti_resonances[1].omega_rad_s,
                                             .omega_p1 = features.resonances[0].omega_rad_s,
                                             .omega_p2 = features.resonances[1].omega_rad_s});
  name_non_collocated(features, m);
  return m;
}

}  // namespace match
