// SPDX-License-Identifier: GPL-3.0-or-later
#include "frf/features.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <complex>
#include <cstddef>
#include <limits>
#include <numbers>
#include <ostream>
#include <sstream>
#include <tuple>
#include <utility>

#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <nlohmann/json.hpp>

#include "common/atomic_file.hpp"
#include "common/enum_names.hpp"
#include "common/text.hpp"
#include "frf/analysis_band.hpp"
#include "frf/error.hpp"
#include "frf/metadata.hpp"

namespace frf {
namespace {

using Complex = std::complex<double>;
constexpr double kTwoPi = 2.0 * std::numbers::pi;
constexpr int kMaxPairsLimit = 10;
constexpr double kCancelOmega = 1e-3;    // |ω_z − ω_p|/ω_p below this: a cancelling pair
constexpr double kCancelZeta = 0.5;      // … with |ζ_z − ζ_p| ≤ this · max(ζ_z, ζ_p)
constexpr double kCloseSections = 0.05;  // neighbouring sections closer than 5 %: a warning
constexpr double kRmsFloor = 1e-10;      // rms log residual treated as exact in the BIC
constexpr double kZetaMin = 1e-7;        // ζ kept in [kZetaMin, kZetaMax] during the fit
constexpr double kZetaMax = 10.0;
constexpr double kBoundSlack = 10.0;   // ζ within this factor of a bound is at the bound
constexpr double kZetaDefault = 0.05;  // start when the half-power width is not found
constexpr int kMaxIterations = 200;
constexpr std::size_t kMinLines = 6;     // fewer gated lines in band: nothing to pick
constexpr std::size_t kMinFrfLines = 3;  // check_frf: fewer lines is not an FRF to look at
// Half-power ζ (docs/MATH.md §7): the crossing is looked for within this factor in ω of the
// extremum, and the ζ found is kept in [kHalfPowerZetaMin, kHalfPowerZetaMax] (a start value:
// a crossing next to the extremum, or none within reach, must not start the fit at ζ ≈ 0 or ≫ 1).
constexpr double kHalfPowerReach = 2.0;
constexpr double kHalfPowerZetaMin = 1e-4;
constexpr double kHalfPowerZetaMax = 0.7;
// Levenberg–Marquardt: λ starts at kLambdaStart, is divided by kLambdaFactor after an accepted
// step (not below kLambdaMin) and multiplied by it after a rejected one; no step is found once
// λ reaches kLambdaMax. kScaleFloor keeps Marquardt's diagonal scaling positive for a parameter
// the lines do not see; kConverged is the relative cost gain and the step size (in θ) below
// which the fit has converged.
constexpr double kLambdaStart = 1e-3;
constexpr double kLambdaMin = 1e-15;
constexpr double kLambdaMax = 1e16;
constexpr double kLambdaFactor = 4.0;
constexpr double kScaleFloor = 1e-24;
constexpr double kConverged = 1e-12;
// A section that moved more than this factor in ω below the first or above the last line used
// is not something the lines measure: the fit is rejected.
constexpr double kBandReach = 2.0;
// The correlation length is at most K / kCorrelationCapDivisor for K lines.
constexpr double kCorrelationCapDivisor = 10.0;
// A fit with RSS ≤ kExactFitFactor · n · kRmsFloor² (rms log error ≤ 10 kRmsFloor) is exact:
// no more pairs are tried beyond it.
constexpr double kExactFitFactor = 100.0;
// With coherence the weights are inverse variances, and the dispersion ĉ is at least this.
constexpr double kMinWeightedDispersion = 1.0;
// Coherence warnings look at the lines within max(kNearZetas · ζ, kNearMin) · f of a section's
// frequency f: twice its half-power half-width, at least 2 %.
constexpr double kNearZetas = 2.0;
constexpr double kNearMin = 0.02;

/// A line used for picking and fitting: ω [rad/s], the measured G, its weight (docs/MATH.md §8).
struct Line {
  double omega;
  Complex g;
  double weight;
  Complex log_g = std::log(g);  // log Ĝ, once
  double sqrt_weight = std::sqrt(weight);
};

/// A local extremum of log|G| at line `index` of the gated lines.
struct Extremum {
  std::size_t index;
  bool is_max;
};

/// Local extrema of y (plateaus count once, at their middle); they alternate min/max.
std::vector<Extremum> turning_points(const std::vector<double>& y) {
  // Runs of equal values, then the runs lower or higher than both neighbours.
  std::vector<std::pair<std::size_t, std::size_t>> runs;
  for (std::size_t i = 0; i < y.size();) {
    std::size_t j = i;
    while (j + 1 < y.size() && y[j + 1] == y[i]) ++j;
    runs.emplace_back(i, j);
    i = j + 1;
  }
  std::vector<Extremum> out;
  for (std::size_t r = 1; r + 1 < runs.size(); ++r) {
    const double v = y[runs[r].first];
    const double before = y[runs[r - 1].first];
    const double after = y[runs[r + 1].first];
    const std::size_t mid = (runs[r].first + runs[r].second) / 2;
    if (v > before && v > after) out.push_back({mid, true});
    if (v < before && v < after) out.push_back({mid, false});
  }
  return out;
}

/// Persistence simplification: repeatedly drop the adjacent min/max couple with the smallest
/// level difference, or an extremum at either end whose difference to the end line's level is
/// the smallest. Returns, for each pair count m = floor(size/2), the most simplified sequence
/// with that count (index m; entry 0 unused).
std::vector<std::vector<Extremum>> simplify(const std::vector<double>& y, std::vector<Extremum> e) {
  std::vector<std::vector<Extremum>> by_count(e.size() / 2 + 1);
  while (!e.empty()) {
    by_count[e.size() / 2] = e;
    const double first = y.front();
    const double last = y.back();
    double best = std::abs(first - y[e.front().index]);
    std::size_t where = 0;
    bool couple = false;
    for (std::size_t i = 0; i + 1 < e.size(); ++i) {
      const double d = std::abs(y[e[i].index] - y[e[i + 1].index]);
      if (d < best) {
        best = d;
        where = i;
        couple = true;
      }
    }
    if (std::abs(last - y[e.back().index]) < best) {
      where = e.size() - 1;
      couple = false;
    }
    const auto at = e.begin() + static_cast<std::ptrdiff_t>(where);
    e.erase(at, at + (couple ? 2 : 1));
  }
  return by_count;
}

/// ζ from the half-power width around extremum `x` (docs/MATH.md §7: ζ ≈ Δω/(2ω)); the crossing of
/// log|G| = y_x ∓ ½ ln 2 is looked for within a factor 2 in ω on each side.
double half_power_zeta(const std::vector<Line>& lines, const std::vector<double>& y,
                       const Extremum& x) {
  const double level = y[x.index] + (x.is_max ? -0.5 : 0.5) * std::log(2.0);
  const double w0 = lines[x.index].omega;
  auto crossed = [&](std::size_t i) { return x.is_max ? y[i] <= level : y[i] >= level; };
  auto beyond = [&](std::size_t i) { return x.is_max ? y[i] > y[x.index] : y[i] < y[x.index]; };
  auto crossing = [&](std::size_t inside, std::size_t outside) {
    const double t = (level - y[inside]) / (y[outside] - y[inside]);
    return lines[inside].omega + t * (lines[outside].omega - lines[inside].omega);
  };
  double lo = std::numeric_limits<double>::quiet_NaN();
  double hi = lo;
  for (std::size_t i = x.index; i > 0 && lines[i - 1].omega > w0 / kHalfPowerReach; --i) {
    if (beyond(i - 1)) break;
    if (crossed(i - 1)) {
      lo = crossing(i, i - 1);
      break;
    }
  }
  for (std::size_t i = x.index; i + 1 < lines.size() && lines[i + 1].omega < kHalfPowerReach * w0;
       ++i) {
    if (beyond(i + 1)) break;
    if (crossed(i + 1)) {
      hi = crossing(i, i + 1);
      break;
    }
  }
  double zeta = kZetaDefault;
  if (std::isfinite(lo) && std::isfinite(hi)) {
    zeta = (hi - lo) / (2.0 * w0);
  } else if (std::isfinite(lo)) {
    zeta = (w0 - lo) / w0;
  } else if (std::isfinite(hi)) {
    zeta = (hi - w0) / w0;
  }
  return std::clamp(zeta, kHalfPowerZetaMin, kHalfPowerZetaMax);
}

/// The product model's sections: θ = [log J_tot, (log ω_z, ζ_z, log ω_p, ζ_p) per pair].
struct Model {
  Eigen::VectorXd theta;
  int pairs() const { return static_cast<int>((theta.size() - 1) / 4); }
  double omega_z(int i) const { return std::exp(theta(1 + 4 * i)); }
  double zeta_z(int i) const { return theta(2 + 4 * i); }
  double omega_p(int i) const { return std::exp(theta(3 + 4 * i)); }
  double zeta_p(int i) const { return theta(4 + 4 * i); }
};

/// s²/ω_n² + 2ζ s/ω_n + 1 at s = jω.
// NOLINTBEGIN(bugprone-easily-swappable-parameters): ω, ω_n, ζ in the order of s²/ω_n² + 2ζ s/ω_n +
// 1
Complex section(double omega, double omega_n, double zeta) {
  // NOLINTEND(bugprone-easily-swappable-parameters)
  const double x = omega / omega_n;
  return {1.0 - x * x, 2.0 * zeta * x};
}

/// The weighted complex log residuals √w (log G_θ − log Ĝ), real parts then imaginary parts
/// (wrapped into (−π, π]), and optionally the Jacobian. G_θ = Z/(J_tot P) with Z, P the products
/// of the zero and pole sections, so each line takes one log, ½ ln(|Z|²/|P|²), and one atan2,
/// arg(Z P̄ conj(Ĝ)): the sum of the sections' arguments modulo 2π, which the wrap needs
/// anyway. Z and P stay far inside double range: |q| ≤ (ω/ω_n)² per section, ≤ 10 sections.
void residuals(const Model& m, const std::vector<Line>& lines, Eigen::VectorXd& r,
               Eigen::MatrixXd* jac) {
  const auto k = static_cast<Eigen::Index>(lines.size());
  const int n = m.pairs();
  r.resize(2 * k);
  if (jac != nullptr) jac->resize(2 * k, m.theta.size());
  // ω_n and ζ of each section: pair p's zero at 2p, its pole at 2p + 1.
  std::vector<std::pair<double, double>> sections;
  sections.reserve(2 * static_cast<std::size_t>(n));
  for (int p = 0; p < n; ++p) {
    sections.emplace_back(m.omega_z(p), m.zeta_z(p));
    sections.emplace_back(m.omega_p(p), m.zeta_p(p));
  }
  for (Eigen::Index i = 0; i < k; ++i) {
    const Line& l = lines[static_cast<std::size_t>(i)];
    const double sw = l.sqrt_weight;
    Complex zeros = 1.0;
    Complex poles = 1.0;
    for (std::size_t j = 0; j < sections.size(); ++j) {
      const bool is_zero = j % 2 == 0;
      const auto [wn, zeta] = sections[j];
      const Complex q = section(l.omega, wn, zeta);
      (is_zero ? zeros : poles) *= q;
      if (jac != nullptr) {
        const double sign = is_zero ? 1.0 : -1.0;
        const double x = l.omega / wn;
        const Complex inv_q = std::conj(q) / std::norm(q);
        const Complex d_log_omega = Complex(2.0 * x * x, -2.0 * zeta * x) * inv_q;
        const Complex d_zeta = Complex(0.0, 2.0 * x) * inv_q;
        const auto col = static_cast<Eigen::Index>(1 + 2 * j);
        (*jac)(i, col) = sw * sign * d_log_omega.real();
        (*jac)(i + k, col) = sw * sign * d_log_omega.imag();
        (*jac)(i, col + 1) = sw * sign * d_zeta.real();
        (*jac)(i + k, col + 1) = sw * sign * d_zeta.imag();
      }
    }
    const Complex phase = zeros * std::conj(poles) * std::conj(l.g);
    r(i) = sw * (0.5 * std::log(std::norm(zeros) / std::norm(poles)) - m.theta(0) - l.log_g.real());
    r(i + k) = sw * std::atan2(phase.imag(), phase.real());
    if (jac != nullptr) {
      (*jac)(i, 0) = -sw;
      (*jac)(i + k, 0) = 0.0;
    }
  }
}

void clamp_zetas(Model& m) {
  for (int p = 0; p < m.pairs(); ++p) {
    m.theta(2 + 4 * p) = std::clamp(m.theta(2 + 4 * p), kZetaMin, kZetaMax);
    m.theta(4 + 4 * p) = std::clamp(m.theta(4 + 4 * p), kZetaMin, kZetaMax);
  }
}

/// Levenberg–Marquardt (Marquardt's diagonal scaling, each step from the damped normal
/// equations; at most 25 parameters). Returns the final sum of squares and the iteration count.
std::pair<double, int> levenberg_marquardt(Model& m, const std::vector<Line>& lines) {
  Eigen::VectorXd r;
  Eigen::MatrixXd jac;
  residuals(m, lines, r, &jac);
  double cost = r.squaredNorm();
  double lambda = kLambdaStart;
  int iter = 0;
  for (; iter < kMaxIterations; ++iter) {
    Eigen::MatrixXd normal = Eigen::MatrixXd::Zero(jac.cols(), jac.cols());
    normal.selfadjointView<Eigen::Lower>().rankUpdate(jac.transpose());
    normal.triangularView<Eigen::StrictlyUpper>() = normal.transpose();
    const Eigen::VectorXd gradient = jac.transpose() * r;
    const Eigen::VectorXd scale = normal.diagonal().cwiseMax(kScaleFloor);
    bool accepted = false;
    Eigen::VectorXd step;
    while (lambda < kLambdaMax) {
      Eigen::MatrixXd damped = normal;
      damped.diagonal() += lambda * scale;
      step = -damped.ldlt().solve(gradient);
      Model trial{m.theta + step};
      clamp_zetas(trial);
      Eigen::VectorXd r_trial;
      residuals(trial, lines, r_trial, nullptr);
      const double c = r_trial.squaredNorm();
      if (std::isfinite(c) && c <= cost) {
        step = trial.theta - m.theta;
        m = std::move(trial);
        const double gain = cost - c;
        cost = c;
        lambda = std::max(lambda / kLambdaFactor, kLambdaMin);
        accepted = true;
        // Converged: the step is negligible, or the cost no longer falls (a noisy minimum).
        if (gain <= kConverged * (cost + gain) || step.lpNorm<Eigen::Infinity>() < kConverged) {
          return {cost, iter + 1};
        }
        break;
      }
      lambda *= kLambdaFactor;
    }
    if (!accepted) break;
    residuals(m, lines, r, &jac);
  }
  return {cost, iter};
}

/// The pairs of one candidate count: the picks and the notes about dropped edge extrema.
struct Picks {
  std::vector<std::pair<Extremum, Extremum>> pairs;  // (anti-resonance, resonance)
  std::vector<std::string> notes;
  bool pole_first = false;  // the sequence starts with a maximum: not a collocated pattern
};

double hz(double omega) { return omega / kTwoPi; }

Picks make_pairs(std::vector<Extremum> seq, const std::vector<Line>& lines) {
  Picks out;
  if (seq.size() % 2 == 1) {
    if (seq.front().is_max) {
      out.notes.push_back("the resonance picked at " + num(hz(lines[seq.front().index].omega)) +
                          " Hz has no anti-resonance below it in the band; not used");
      seq.erase(seq.begin());
    } else {
      out.notes.push_back("the anti-resonance picked at " + num(hz(lines[seq.back().index].omega)) +
                          " Hz has no resonance above it in the band; not used");
      seq.pop_back();
    }
  }
  out.pole_first = !seq.empty() && seq.front().is_max;
  for (std::size_t i = 0; i + 1 < seq.size(); i += 2) {
    const Extremum a = seq[i];
    const Extremum b = seq[i + 1];
    out.pairs.emplace_back(a.is_max ? b : a, a.is_max ? a : b);
  }
  return out;
}

/// The start of the fit: sections from the picks, log J_tot the weighted mean of the rest.
Model start_model(const Picks& picks, const std::vector<Line>& lines,
                  const std::vector<double>& y) {
  const auto n = static_cast<Eigen::Index>(picks.pairs.size());
  Model m{Eigen::VectorXd::Zero(1 + 4 * n)};
  for (Eigen::Index p = 0; p < n; ++p) {
    const auto& [z, pk] = picks.pairs[static_cast<std::size_t>(p)];
    const double zz = half_power_zeta(lines, y, z);
    const double zp = half_power_zeta(lines, y, pk);
    // The section's |G| extremum lies at ω_n √(1 − 2ζ²) (docs/MATH.md §7).
    m.theta(1 + 4 * p) = std::log(lines[z.index].omega / std::sqrt(1.0 - 2.0 * zz * zz));
    m.theta(2 + 4 * p) = zz;
    m.theta(3 + 4 * p) = std::log(lines[pk.index].omega / std::sqrt(1.0 - 2.0 * zp * zp));
    m.theta(4 + 4 * p) = zp;
  }
  Eigen::VectorXd r;
  residuals(m, lines, r, nullptr);  // with log J_tot = 0: r_re = √w (Re log P − ln|Ĝ|)
  double sum = 0.0;
  double wsum = 0.0;
  for (std::size_t i = 0; i < lines.size(); ++i) {
    const double sw = lines[i].sqrt_weight;
    if (sw > 0.0) {
      sum += sw * r(static_cast<Eigen::Index>(i));
      wsum += lines[i].weight;
    }
  }
  m.theta(0) = sum / wsum;
  return m;
}

/// One candidate count's outcome.
struct Candidate {
  int pairs = 0;
  Model model;
  Picks picks;
  double rss = 0.0;
  double bic = 0.0;
  int iterations = 0;
  std::string rejected;       // why it was rejected, or empty
  bool extended = false;      // started from the previous fit and its residual, not from picks
  bool beyond_picks = false;  // more pairs than |G| has extremum pairs
};

/// The model plus one pair started where it misses most: a pole at the largest excess of
/// ln|Ĝ| over the model, a zero at the largest deficit, ζ = 0.05.
Model extend(const Model& m, const std::vector<Line>& lines) {
  Eigen::VectorXd r;
  residuals(m, lines, r, nullptr);
  std::size_t over = 0;
  std::size_t under = 0;
  double best_over = -std::numeric_limits<double>::infinity();
  double best_under = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < lines.size(); ++i) {
    if (!(lines[i].weight > 0.0)) continue;
    const double e = r(static_cast<Eigen::Index>(i)) / lines[i].sqrt_weight;  // model − data
    if (-e > best_over) {
      best_over = -e;
      over = i;
    }
    if (-e < best_under) {
      best_under = -e;
      under = i;
    }
  }
  Model out{Eigen::VectorXd(m.theta.size() + 4)};
  out.theta.head(m.theta.size()) = m.theta;
  out.theta.tail(4) << std::log(lines[under].omega), kZetaDefault, std::log(lines[over].omega),
      kZetaDefault;
  return out;
}

/// The integrated autocorrelation length L = 1 + 2 Σ_{d≥1} ρ(d) of the fit's residuals along
/// the lines (real and imaginary parts together), the sum stopped at the first ρ(d) ≤ 0
/// (Geyer's initial positive sequence) and L kept within [1, K/10] for K lines.
double correlation_length(const Model& m, const std::vector<Line>& lines) {
  Eigen::VectorXd r;
  residuals(m, lines, r, nullptr);
  const auto k = static_cast<Eigen::Index>(lines.size());
  const double r0 = r.squaredNorm();
  if (!(r0 > 0.0)) return 1.0;
  const double cap = std::max(1.0, static_cast<double>(k) / kCorrelationCapDivisor);
  double length = 1.0;
  for (Eigen::Index d = 1; d < k && length < cap; ++d) {
    const double rho =
        (r.head(k - d).dot(r.segment(d, k - d)) + r.segment(k, k - d).dot(r.tail(k - d))) / r0;
    if (rho <= 0.0) break;
    length += 2.0 * rho;
  }
  return std::min(length, cap);
}

/// Sorted sections (ω, ζ) of the model's zeros and poles.
std::pair<std::vector<std::pair<double, double>>, std::vector<std::pair<double, double>>>
sorted_sections(const Model& m) {
  std::vector<std::pair<double, double>> zeros;
  std::vector<std::pair<double, double>> poles;
  for (int p = 0; p < m.pairs(); ++p) {
    zeros.emplace_back(m.omega_z(p), m.zeta_z(p));
    poles.emplace_back(m.omega_p(p), m.zeta_p(p));
  }
  std::sort(zeros.begin(), zeros.end());
  std::sort(poles.begin(), poles.end());
  return {zeros, poles};
}

/// z1 < p1 < z2 < p2 < …, as a collocated chain's FRF has (docs/MATH.md §7).
bool interlaced(const std::vector<std::pair<double, double>>& zeros,
                const std::vector<std::pair<double, double>>& poles) {
  for (std::size_t i = 0; i < zeros.size(); ++i) {
    if (!(zeros[i].first < poles[i].first)) return false;
    if (i + 1 < zeros.size() && !(poles[i].first < zeros[i + 1].first)) return false;
  }
  return true;
}

Section make_section(double omega, double zeta) {
  const double c = 1.0 - 2.0 * zeta * zeta;
  return {omega, hz(omega), zeta,
          c > 0.0 ? hz(omega * std::sqrt(c)) : std::numeric_limits<double>::quiet_NaN()};
}

std::string why_rejected(const Model& m, double omega_lo, double omega_hi) {
  for (Eigen::Index i = 0; i < m.theta.size(); ++i) {
    if (!std::isfinite(m.theta(i))) return "the fit diverged";
  }
  for (int i = 0; i < m.pairs(); ++i) {
    for (const double w : {m.omega_z(i), m.omega_p(i)}) {
      if (w < omega_lo / kBandReach || w > kBandReach * omega_hi) {
        return "a section moved out of the band, to " + num(hz(w)) + " Hz";
      }
    }
    // A section whose damping the fit drove within kBoundSlack of a bound (ζ ≤ 1e-6, a spike or
    // a step in the data; ζ ≥ 1, no resonance at all) is not a feature.
    for (const auto& [w, zeta, name] : {std::tuple(m.omega_z(i), m.zeta_z(i), "anti-resonance"),
                                        std::tuple(m.omega_p(i), m.zeta_p(i), "resonance")}) {
      if (zeta <= kZetaMin * kBoundSlack || zeta >= kZetaMax / kBoundSlack) {
        return std::string("the ") + name + " at " + num(hz(w)) + " Hz has zeta " + num(zeta) +
               ", outside " + num(kZetaMin * kBoundSlack) + "…" + num(kZetaMax / kBoundSlack) +
               ": not a mode";
      }
    }
    for (int j = 0; j < m.pairs(); ++j) {
      const double wz = m.omega_z(i);
      const double wp = m.omega_p(j);
      const double zz = m.zeta_z(i);
      const double zp = m.zeta_p(j);
      if (std::abs(wz - wp) / wp < kCancelOmega &&
          std::abs(zz - zp) <= kCancelZeta * std::max(zz, zp)) {
        return "the anti-resonance at " + num(hz(wz)) + " Hz and the resonance at " + num(hz(wp)) +
               " Hz cancel (spurious pair)";
      }
    }
  }
  return {};
}

/// The band's limits with kBandTolerance slack: the lines extract_features looks at.
struct Band {
  double lo;
  double hi;
  bool contains(double f) const { return !(f < lo || f > hi); }
};

/// The coherence-gated lines of a band, and how many lines the band has.
struct GatedLines {
  std::vector<Line> lines;
  std::size_t in_band = 0;
};

/// Step 1a: the band's lines with coherence ≥ min_coherence, weighted (docs/MATH.md §8).
GatedLines gate_lines(const Frf& frf, const Band& band, double min_coherence) {
  GatedLines out;
  for (std::size_t i = 0; i < frf.freq_hz.size(); ++i) {
    const double f = frf.freq_hz[i];
    if (!band.contains(f)) continue;
    ++out.in_band;
    double w = 1.0;
    if (!frf.coherence.empty()) {
      const double c = frf.coherence[i];
      if (c < min_coherence) continue;
      w = coherence_weight(c);
    }
    out.lines.push_back({kTwoPi * f, frf.G[i], w});
  }
  return out;
}

/// The lines the fits use, log|Ĝ| on them and the first and last line's ω.
struct FitLines {
  std::vector<Line> lines;
  std::vector<double> y;
  double omega_lo = 0.0;
  double omega_hi = 0.0;

  explicit FitLines(std::vector<Line> gated)
      : lines(std::move(gated)),
        y(lines.size()),
        omega_lo(lines.front().omega),
        omega_hi(lines.back().omega) {
    for (std::size_t i = 0; i < lines.size(); ++i) y[i] = std::log(std::abs(lines[i].g));
  }
  /// n, the number of real log residuals (a real and an imaginary part per line).
  double n_res() const { return 2.0 * static_cast<double>(lines.size()); }
};

/// Fits a candidate from its start model and records why it is rejected, if it is.
void fit(Candidate& c, const FitLines& d) {
  const auto [rss, iterations] = levenberg_marquardt(c.model, d.lines);
  c.rss = rss;
  c.iterations = iterations;
  c.rejected = why_rejected(c.model, d.omega_lo, d.omega_hi);
}

/// Steps 1b–2: the m most persistent extremum pairs for m = 1 … max_pairs (as far as |G| has
/// them), one fit from each. A pick can be a noise wiggle while a true extremum was gated out:
/// each count is also started from the previous fit plus one pair where it misses most, and
/// the better fit kept.
std::vector<Candidate> fit_picked_counts(const FitLines& d, int max_pairs) {
  const std::vector<std::vector<Extremum>> by_count = simplify(d.y, turning_points(d.y));
  const int available = static_cast<int>(by_count.size()) - 1;
  std::vector<Candidate> candidates;
  for (int m = 1; m <= std::min(max_pairs, available); ++m) {
    Candidate c;
    c.pairs = m;
    c.picks = make_pairs(by_count[static_cast<std::size_t>(m)], d.lines);
    c.model = start_model(c.picks, d.lines, d.y);
    fit(c, d);
    if (!candidates.empty() && candidates.back().rejected.empty()) {
      Candidate e;
      e.pairs = m;
      e.picks = c.picks;
      e.extended = true;
      e.model = extend(candidates.back().model, d.lines);
      fit(e, d);
      if (e.rejected.empty() && (!c.rejected.empty() || e.rss < c.rss)) c = std::move(e);
    }
    candidates.push_back(std::move(c));
  }
  return candidates;
}

/// The scale of the quasi-likelihood BIC: the residuals' correlation length L and the
/// dispersion ĉ (see criterion_scale); 1 and 1 when no fit is left to measure them on.
struct CriterionScale {
  double corr_length = 1.0;
  double dispersion = 1.0;
};

/// Estimates on neighbouring lines share data (LPM windows, Welch leakage, smoothing), so their
/// errors are correlated; counting each line as independent lets a spurious pair fit a
/// correlated wiggle. L and ĉ come from the residual of the best fit that is not rejected: the
/// most flexible one, unless a fit with more pairs failed to converge (its RSS is then larger,
/// and its residual, the misfit, would make every line look correlated). ĉ is that fit's
/// residual variance: with coherence (`weighted`) the weights are inverse variances and ĉ is at
/// least 1 (no estimate is believed better than its coherence says); without, the weights are
/// 1 and ĉ is the variance itself.
CriterionScale criterion_scale(const std::vector<Candidate>& candidates, const FitLines& d,
                               bool weighted) {
  const Candidate* flexible = nullptr;
  for (const Candidate& c : candidates) {
    if (c.rejected.empty() && (flexible == nullptr || c.rss <= flexible->rss)) flexible = &c;
  }
  CriterionScale s;
  if (flexible == nullptr) return s;
  s.corr_length = correlation_length(flexible->model, d.lines);
  const double floor = weighted ? kMinWeightedDispersion : kRmsFloor * kRmsFloor;
  s.dispersion = std::max(floor, flexible->rss / (d.n_res() - 1.0 - 4.0 * flexible->pairs));
  return s;
}

/// The quasi-likelihood BIC RSS / (ĉ L) + p ln(n / L), p = 1 + 4m: n / L of the n residuals
/// are independent.
double bic(const Candidate& c, const CriterionScale& s, double n_res) {
  return c.rss / (s.dispersion * s.corr_length) +
         (1.0 + 4.0 * c.pairs) * std::log(n_res / s.corr_length);
}

/// Step 2, continued: pairs that leave no extremum in |G| (a zero and pole close together,
/// well damped). One more pair at a time, started where the last fit misses most, while the
/// BIC improves and the last fit is neither rejected nor exact.
void add_pairs_beyond_picks(std::vector<Candidate>& candidates, const FitLines& d,
                            const CriterionScale& s, int max_pairs) {
  const double n_res = d.n_res();
  while (!candidates.empty() && candidates.back().pairs < max_pairs) {
    const Candidate& last = candidates.back();
    const Candidate* before = candidates.size() < 2 ? nullptr : &candidates[candidates.size() - 2];
    const bool improving = before == nullptr || !before->rejected.empty() || last.bic < before->bic;
    const bool exact = last.rss <= kExactFitFactor * n_res * kRmsFloor * kRmsFloor;
    if (!last.rejected.empty() || !improving || exact) break;
    Candidate c;
    c.pairs = last.pairs + 1;
    c.picks = last.picks;
    c.extended = true;
    c.beyond_picks = true;
    c.model = extend(last.model, d.lines);
    fit(c, d);
    c.bic = bic(c, s, n_res);
    candidates.push_back(std::move(c));
  }
}

/// The chosen fit (nullptr when every fit was rejected) and the account of the choice.
struct Selection {
  const Candidate* best = nullptr;
  std::string text;
};

/// Step 3: the count by BIC among the fits that are not rejected; a collocated chain
/// interlaces, so an interlacing fit is preferred to any that does not.
Selection select_count(const std::vector<Candidate>& candidates, const CriterionScale& s,
                       const FitLines& d) {
  const double n_res = d.n_res();
  std::ostringstream sel;
  sel << "BIC = RSS/(c L) + p ln(n/L) over n = " << 2 * d.lines.size() << " real log residuals of "
      << d.lines.size() << " lines, correlation length L = " << num(s.corr_length)
      << ", dispersion c = " << num(s.dispersion) << ", p = 1 + 4m; interlacing fits first:";
  const Candidate* best = nullptr;
  const Candidate* best_interlaced = nullptr;
  for (const Candidate& c : candidates) {
    sel << " m=" << c.pairs << (c.extended ? " (one pair more, started from the residual)" : "")
        << ": ";
    if (!c.rejected.empty()) {
      sel << "rejected (" << c.rejected << ");";
      continue;
    }
    const auto [z, p] = sorted_sections(c.model);
    const bool ordered = interlaced(z, p);
    sel << "BIC " << num(c.bic) << ", rms log error " << num(std::sqrt(c.rss / n_res)) << ", "
        << c.iterations << " iterations" << (ordered ? "" : ", not interlacing") << ";";
    if (best == nullptr || c.bic < best->bic) best = &c;
    if (ordered && (best_interlaced == nullptr || c.bic < best_interlaced->bic)) {
      best_interlaced = &c;
    }
  }
  if (best_interlaced != nullptr) best = best_interlaced;
  if (best != nullptr) sel << " chosen m=" << best->pairs;
  return {best, sel.str()};
}

using Sections = std::vector<std::pair<double, double>>;  // (ω, ζ) of zeros or of poles

/// The warning for fitted sections that do not interlace.
// NOLINTBEGIN(bugprone-easily-swappable-parameters): zeros, then poles, as in every Features field
std::string interlacing_warning(const Sections& zeros, const Sections& poles) {
  // NOLINTEND(bugprone-easily-swappable-parameters)
  std::ostringstream w;
  w << "not interlacing (a collocated chain has z1 < p1 < z2 < …): anti-resonances";
  for (const auto& z : zeros) w << ' ' << num(hz(z.first));
  w << " Hz, resonances";
  for (const auto& p : poles) w << ' ' << num(hz(p.first));
  w << " Hz";
  return w.str();
}

/// Neighbouring sections closer than kCloseSections (a weakly coupled mode, or two modes
/// close by).
void add_close_pair_warnings(const Sections& zeros, const Sections& poles,
                             std::vector<std::string>& warnings) {
  std::vector<std::pair<double, bool>> all;  // (ω, is a pole)
  all.reserve(zeros.size() + poles.size());
  for (const auto& z : zeros) all.emplace_back(z.first, false);
  for (const auto& p : poles) all.emplace_back(p.first, true);
  std::sort(all.begin(), all.end());
  for (std::size_t i = 0; i + 1 < all.size(); ++i) {
    const double gap = (all[i + 1].first - all[i].first) / all[i + 1].first;
    if (gap < kCloseSections) {
      warnings.push_back(std::string("close pair: the ") +
                         (all[i].second ? "resonance" : "anti-resonance") + " at " +
                         num(hz(all[i].first)) + " Hz and the " +
                         (all[i + 1].second ? "resonance" : "anti-resonance") + " at " +
                         num(hz(all[i + 1].first)) + " Hz are " + num(100.0 * gap) + " % apart");
    }
  }
}

/// Fewer pairs chosen than picked, and the picked counts whose fit was rejected.
void add_count_warnings(const Candidate& best, const std::vector<Candidate>& candidates,
                        std::vector<std::string>& warnings) {
  int picked = 0;
  for (const Candidate& c : candidates) {
    if (!c.beyond_picks) picked = c.pairs;
  }
  if (best.pairs < picked) {
    warnings.push_back("pair count chosen by BIC: " + std::to_string(best.pairs) + " of " +
                       std::to_string(picked) + " candidate pairs kept (see model_selection)");
  }
  for (const Candidate& c : candidates) {
    if (!c.rejected.empty() && !c.beyond_picks) {
      warnings.push_back("the fit with " + std::to_string(c.pairs) +
                         " pairs was rejected: " + c.rejected);
    }
  }
}

/// Step 4: the chosen fit's sections, gains and error, and the warnings about it.
void report(const Candidate& best, const std::vector<Candidate>& candidates, double n_res,
            Features& out) {
  const Model& m = best.model;
  const auto [zeros, poles] = sorted_sections(m);
  double ratio = 1.0;
  for (int p = 0; p < m.pairs(); ++p) {
    ratio *= (m.omega_p(p) * m.omega_p(p)) / (m.omega_z(p) * m.omega_z(p));
  }
  for (const auto& [w, z] : zeros) out.anti_resonances.push_back(make_section(w, z));
  for (const auto& [w, z] : poles) out.resonances.push_back(make_section(w, z));
  const double j_tot = std::exp(m.theta(0));
  out.dc_gain = 1.0 / j_tot;
  out.hf_gain = ratio / j_tot;
  out.rms_log_error = std::sqrt(best.rss / n_res);
  out.status = Features::Status::ok;

  for (const std::string& note : best.picks.notes) out.warnings.push_back(note);
  if (best.picks.pole_first) {
    out.warnings.emplace_back(
        "the lowest extremum in the band is a maximum: the band starts above an "
        "anti-resonance, or the plant is not collocated");
  }
  if (!interlaced(zeros, poles)) out.warnings.push_back(interlacing_warning(zeros, poles));
  add_close_pair_warnings(zeros, poles, out.warnings);
  add_count_warnings(best, candidates, out.warnings);
}

/// Lines gated out by coherence around a section: what it reports there is less certain.
void add_coherence_warnings(const Frf& frf, const Band& band, double min_coherence, Features& out) {
  auto check = [&](const Section& s, const char* what) {
    const double width = std::max(kNearZetas * s.zeta, kNearMin);
    std::size_t near = 0;
    std::size_t low = 0;
    for (std::size_t i = 0; i < frf.freq_hz.size(); ++i) {
      const double f = frf.freq_hz[i];
      if (!band.contains(f) || std::abs(f - s.freq_hz) > width * s.freq_hz) continue;
      ++near;
      if (frf.coherence[i] < min_coherence) ++low;
    }
    if (low > 0) {
      out.warnings.push_back("low coherence around the " + std::string(what) + " at " +
                             num(s.freq_hz) + " Hz: " + std::to_string(low) + " of " +
                             std::to_string(near) + " lines below " + num(min_coherence) +
                             " were not used");
    }
  };
  for (const Section& s : out.anti_resonances) check(s, "anti-resonance");
  for (const Section& s : out.resonances) check(s, "resonance");
}

}  // namespace

void FeatureOptions::validate() const {
  check_band_option(band_lo_hz, band_hi_hz);
  if (!(min_coherence >= 0.0 && min_coherence <= 1.0)) {
    fail("--min-coherence", "must be between 0 and 1, got " + num(min_coherence));
  }
  if (max_pairs < 1 || max_pairs > kMaxPairsLimit) {
    fail("--max-pairs", "must be between 1 and " + std::to_string(kMaxPairsLimit) + ", got " +
                            std::to_string(max_pairs));
  }
}

constexpr frfkit::EnumNames<Features::Status, 2> kStatusNames{
    {{{Features::Status::ok, "ok"}, {Features::Status::no_pair_in_band, "no_pair_in_band"}}}};

std::string_view to_string(Features::Status s) { return kStatusNames.name(s); }

std::optional<Features::Status> features_status_from_string(std::string_view name) {
  return kStatusNames.value(name);
}

Features extract_features(const Frf& frf, const FeatureOptions& options) {
  options.validate();
  check_frf(frf, kMinFrfLines);
  Features out;
  out.status = Features::Status::no_pair_in_band;
  if (options.band_lo_hz == 0.0 && options.band_hi_hz == 0.0) {
    const AnalysisBand chosen = analysis_band(frf);
    std::tie(out.band_lo_hz, out.band_hi_hz, out.band_reason) =
        std::tuple(chosen.lo_hz, chosen.hi_hz, chosen.reason);
  } else {
    std::tie(out.band_lo_hz, out.band_hi_hz) =
        resolve_band(frf, options.band_lo_hz, options.band_hi_hz);
    out.band_reason = "--band";
  }
  const Band band{out.band_lo_hz * (1.0 - kBandTolerance), out.band_hi_hz * (1.0 + kBandTolerance)};
  const std::string band_name = band_text(out.band_lo_hz, out.band_hi_hz);
  const std::string none = "no anti-resonance/resonance pair in " + band_name + ": ";

  GatedLines gated = gate_lines(frf, band, options.min_coherence);
  if (gated.lines.size() < kMinLines) {
    out.message = none + "only " + std::to_string(gated.lines.size()) + " of its " +
                  std::to_string(gated.in_band) +
                  " lines have coherence >= " + num(options.min_coherence);
    return out;
  }
  const FitLines d(std::move(gated.lines));
  std::vector<Candidate> candidates = fit_picked_counts(d, options.max_pairs);
  // The criterion's scale from the pick-started fits, then their BIC and the fits beyond them.
  const CriterionScale scale = criterion_scale(candidates, d, !frf.coherence.empty());
  for (Candidate& c : candidates) c.bic = bic(c, scale, d.n_res());
  add_pairs_beyond_picks(candidates, d, scale, options.max_pairs);
  if (candidates.empty()) {
    out.message = none + "|G| has no local minimum and maximum on the " +
                  std::to_string(d.lines.size()) + " lines used";
    return out;
  }

  Selection selection = select_count(candidates, scale, d);
  out.model_selection = std::move(selection.text);
  if (selection.best == nullptr) {
    out.message = none + "every fit was rejected as spurious (" + candidates.back().rejected + ")";
    return out;
  }
  const Candidate& best = *selection.best;
  report(best, candidates, d.n_res(), out);
  if (!frf.coherence.empty()) add_coherence_warnings(frf, band, options.min_coherence, out);
  out.message = std::to_string(best.pairs) + (best.pairs == 1 ? " pair" : " pairs") + " in " +
                band_name + " (chosen by BIC), rms log error " + num(out.rms_log_error);
  return out;
}

void write_features(const std::string& path, const Features& f, const Frf& source) {
  if (f.status != Features::Status::ok) return;
  nlohmann::ordered_json j;
  j["format"] = "frfkit.features/1";
  j["band_hz"] = {f.band_lo_hz, f.band_hi_hz};
  j["band_reason"] = f.band_reason;
  j["dc_gain"] = f.dc_gain;
  j["hf_gain"] = f.hf_gain;
  auto sections = [](const std::vector<Section>& list) {
    nlohmann::ordered_json a = nlohmann::ordered_json::array();
    for (const Section& s : list) {
      nlohmann::ordered_json e;
      e["omega_rad_s"] = s.omega_rad_s;
      e["freq_hz"] = s.freq_hz;
      e["zeta"] = s.zeta;
      if (std::isfinite(s.peak_freq_hz)) e["peak_freq_hz"] = s.peak_freq_hz;
      a.push_back(std::move(e));
    }
    return a;
  };
  j["anti_resonances"] = sections(f.anti_resonances);
  j["resonances"] = sections(f.resonances);
  j["warnings"] = f.warnings;
  if (const auto hold = find_meta(source.metadata, "hold")) j["hold"] = *hold;
  j["model_selection"] = f.model_selection;
  j["status"] = std::string(to_string(f.status));
  const std::string text = j.dump(2);
  write_file_atomically(path, [&](std::ostream& os) { os << text << '\n'; });
}

}  // namespace frf
