// SPDX-License-Identifier: GPL-3.0-or-later
#include "frf/features.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <complex>
#include <cstddef>
#include <functional>
#include <limits>
#include <numbers>
#include <ostream>
#include <sstream>
#include <tuple>
#include <utility>

#include <Eigen/Core>
#include <nlohmann/json.hpp>

#include "common/atomic_file.hpp"
#include "common/enum_names.hpp"
#include "common/text.hpp"
#include "features/product_model.hpp"
#include "frf/analysis_band.hpp"
#include "frf/error.hpp"
#include "frf/line_correlation.hpp"
#include "frf/metadata.hpp"

namespace frf {
namespace {

using detail::Complex;
using detail::kZetaMax;
using detail::kZetaMin;
using detail::Line;
using detail::Model;
using detail::Sections;
constexpr double kTwoPi = 2.0 * std::numbers::pi;
constexpr int kMaxPairsLimit = 10;
constexpr double kCancelOmega = 1e-3;    // |ω_z − ω_p|/ω_p below this: a cancelling pair
constexpr double kCancelZeta = 0.5;      // … with |ζ_z − ζ_p| ≤ this · max(ζ_z, ζ_p)
constexpr double kCloseSections = 0.05;  // neighbouring sections closer than 5 %: a warning
// A resonance above the FRF's top line / kEndMargin: a sweep that ends there biases it (a warning).
constexpr double kEndMargin = 1.25;
constexpr double kRmsFloor = 1e-10;      // rms log residual treated as exact in the BIC
constexpr double kBoundSlack = 10.0;     // ζ within this factor of a bound is at the bound
constexpr double kZetaDefault = 0.05;    // start when the half-power width is not found
constexpr std::size_t kMinLines = 6;     // fewer gated lines in band: nothing to pick
constexpr std::size_t kMinFrfLines = 3;  // check_frf: fewer lines is not an FRF to look at
// Half-power ζ (docs/MATH.md §7): the crossing is looked for within this factor in ω of the
// extremum, and the ζ found is kept in [kHalfPowerZetaMin, kHalfPowerZetaMax] (a start value:
// a crossing next to the extremum, or none within reach, must not start the fit at ζ ≈ 0 or ≫ 1).
constexpr double kHalfPowerReach = 2.0;
constexpr double kHalfPowerZetaMin = 1e-4;
constexpr double kHalfPowerZetaMax = 0.7;
// A section that moved more than this factor in ω below the first or above the last line used
// is not something the lines measure: the fit is rejected.
constexpr double kBandReach = 2.0;
// A fit that has been rejectable (why_rejected) for kRejectedPatience accepted steps in a row
// is given up, rejected: on the bundled logs a fit that ends accepted is rejectable for at most
// 14 steps on its way, one that ends rejected stays so for up to 200 (docs/MATH.md §7).
constexpr int kRejectedPatience = 20;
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
// A section with no gated line within max(ζ ω_n, kGapSpacings line spacings) of ω_n lies in a
// gap of the lines: not a feature (docs/MATH.md §7.4). An anti-resonance's notch is where the
// output is smallest and coherence lowest, so for zeros the reach is kNotchReach times that: on
// the bundled 20 dB logs real notches have their nearest kept line up to 6.8 ζ ω (9.5 spacings)
// away, a spurious pair in a gap 12 ζ ω (244 spacings).
constexpr double kGapSpacings = 2.0;
constexpr double kNotchReach = 10.0;
// The count search runs on at most this many lines per decade where Ĝ is smooth, every line
// where log Ĝ moves by more than kSearchStep from the last line kept (docs/MATH.md §7.5).
constexpr double kSearchLinesPerDecade = 300.0;
constexpr double kSearchStep = 0.05;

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

/// One step of the persistence simplification: drops the adjacent min/max couple with the
/// smallest level difference, or an extremum at either end whose difference to the end line's
/// level is the smallest.
void simplify_step(const std::vector<double>& y, std::vector<Extremum>& e) {
  const std::size_t end = y.size() - 1;
  const auto level = [&](std::size_t a, std::size_t b) { return std::abs(y[a] - y[b]); };
  double best = level(0, e.front().index);
  std::size_t where = 0;
  bool couple = false;
  for (std::size_t i = 0; i + 1 < e.size(); ++i) {
    const double d = level(e[i].index, e[i + 1].index);
    if (d < best) {
      best = d;
      where = i;
      couple = true;
    }
  }
  if (level(end, e.back().index) < best) {
    where = e.size() - 1;
    couple = false;
  }
  const auto at = e.begin() + static_cast<std::ptrdiff_t>(where);
  e.erase(at, at + (couple ? 2 : 1));
}

/// Persistence simplification (simplify_step until nothing is left). Returns, for each pair
/// count m = floor(size/2), the most simplified sequence with that count (index m; entry 0
/// unused).
std::vector<std::vector<Extremum>> simplify(const std::vector<double>& y, std::vector<Extremum> e) {
  std::vector<std::vector<Extremum>> by_count(e.size() / 2 + 1);
  while (!e.empty()) {
    by_count[e.size() / 2] = e;
    simplify_step(y, e);
  }
  return by_count;
}

/// The same simplification, for each count n = 1 … max_poles of maxima the least simplified
/// sequence with n maxima (the minima of a collocated FRF's notches stay in it) (index n; empty
/// where none has n).
std::vector<std::vector<Extremum>> simplify_by_maxima(const std::vector<double>& y,
                                                      std::vector<Extremum> e, int max_poles) {
  std::vector<std::vector<Extremum>> by_maxima(static_cast<std::size_t>(max_poles) + 1);
  while (!e.empty()) {
    const auto n = std::count_if(e.begin(), e.end(), [](const Extremum& x) { return x.is_max; });
    if (n >= 1 && n <= max_poles && by_maxima[static_cast<std::size_t>(n)].empty()) {
      by_maxima[static_cast<std::size_t>(n)] = e;
    }
    simplify_step(y, e);
  }
  return by_maxima;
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

/// log J_tot of a start: the weighted mean of the log residual of m's sections (θ_0 = 0).
double start_log_gain(const Model& m, const std::vector<Line>& lines) {
  Eigen::VectorXd r;
  detail::residuals(m, lines, r, nullptr);  // with log J_tot = 0: r_re = √w (Re log P − ln|Ĝ|)
  double sum = 0.0;
  double wsum = 0.0;
  for (std::size_t i = 0; i < lines.size(); ++i) {
    const double sw = lines[i].sqrt_weight;
    if (sw > 0.0) {
      sum += sw * r(static_cast<Eigen::Index>(i));
      wsum += lines[i].weight;
    }
  }
  return sum / wsum;
}

/// The start of the fit: sections from the picks, log J_tot the weighted mean of the rest.
Model start_model(const Picks& picks, const std::vector<Line>& lines,
                  const std::vector<double>& y) {
  const auto n = static_cast<Eigen::Index>(picks.pairs.size());
  Model m{Eigen::VectorXd::Zero(1 + 4 * n), static_cast<int>(n), static_cast<int>(n), 0};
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
  m.theta(0) = start_log_gain(m, lines);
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
  std::string rejected;        // why it was rejected, or empty
  bool extended = false;       // started from the previous fit and its residual, not from picks
  bool beyond_picks = false;   // more pairs than |G| has extremum pairs
  bool noncollocated = false;  // n_z < n_p zero and pole sections and n_p − n_z real zeros
};

/// The model plus one pair started where it misses most: a pole at the largest excess of
/// ln|Ĝ| over the model, a zero at the largest deficit, ζ = 0.05.
Model extend(const Model& m, const std::vector<Line>& lines) {
  Eigen::VectorXd r;
  detail::residuals(m, lines, r, nullptr);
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
  Model out{Eigen::VectorXd(m.theta.size() + 4), m.n_z + 1, m.n_p + 1, 0};
  out.theta.head(m.theta.size()) = m.theta;
  out.theta.tail(4) << std::log(lines[under].omega), kZetaDefault, std::log(lines[over].omega),
      kZetaDefault;
  return out;
}

/// The integrated autocorrelation length of the fit's residuals along the lines
/// (frf::line_correlation), kept within [1, K/10] for K lines.
double correlation_length(const Model& m, const std::vector<Line>& lines) {
  Eigen::VectorXd r;
  detail::residuals(m, lines, r, nullptr);
  const double cap = static_cast<double>(lines.size()) / kCorrelationCapDivisor;
  return line_correlation({r.data(), static_cast<std::size_t>(r.size())}, cap).length;
}

/// Sorted sections (ω, ζ) of the model's zeros and poles.
std::pair<std::vector<std::pair<double, double>>, std::vector<std::pair<double, double>>>
sorted_sections(const Model& m) {
  std::vector<std::pair<double, double>> zeros;
  std::vector<std::pair<double, double>> poles;
  zeros.reserve(static_cast<std::size_t>(m.n_z));
  poles.reserve(static_cast<std::size_t>(m.n_p));
  for (int i = 0; i < m.n_z; ++i) zeros.emplace_back(m.omega_z(i), m.zeta_z(i));
  for (int i = 0; i < m.n_p; ++i) poles.emplace_back(m.omega_p(i), m.zeta_p(i));
  std::sort(zeros.begin(), zeros.end());
  std::sort(poles.begin(), poles.end());
  return {zeros, poles};
}

/// z1 < p1 < z2 < p2 < …, as a collocated chain's FRF has (docs/MATH.md §7); false when there are
/// more zeros than poles (a non-collocated fit's can be, §7.2).
bool interlaced(const std::vector<std::pair<double, double>>& zeros,
                const std::vector<std::pair<double, double>>& poles) {
  if (zeros.size() > poles.size()) return false;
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

/// Zero i and pole i (where the model has them), as (ω, ζ, name).
std::vector<std::tuple<double, double, const char*>> sections_at(const Model& m, int i) {
  std::vector<std::tuple<double, double, const char*>> out;
  if (i < m.n_z) out.emplace_back(m.omega_z(i), m.zeta_z(i), "anti-resonance");
  if (i < m.n_p) out.emplace_back(m.omega_p(i), m.zeta_p(i), "resonance");
  return out;
}

/// Why zero i cancels a pole of the model, or empty.
std::string cancelling(const Model& m, int i) {
  for (int j = 0; j < m.n_p; ++j) {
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
  return {};
}

std::string why_rejected(const Model& m, double omega_lo, double omega_hi) {
  for (Eigen::Index i = 0; i < m.theta.size(); ++i) {
    if (!std::isfinite(m.theta(i))) return "the fit diverged";
  }
  for (int i = 0; i < std::max(m.n_z, m.n_p); ++i) {
    const auto at = sections_at(m, i);
    for (const auto& [w, zeta, name] : at) {
      if (w < omega_lo / kBandReach || w > kBandReach * omega_hi) {
        return "a section moved out of the band, to " + num(hz(w)) + " Hz";
      }
    }
    // A section whose damping the fit drove within kBoundSlack of a bound (ζ ≤ 1e-6, a spike or
    // a step in the data; ζ ≥ 1, no resonance at all) is not a feature.
    for (const auto& [w, zeta, name] : at) {
      if (zeta <= kZetaMin * kBoundSlack || zeta >= kZetaMax / kBoundSlack) {
        return std::string("the ") + name + " at " + num(hz(w)) + " Hz has zeta " + num(zeta) +
               ", outside " + num(kZetaMin * kBoundSlack) + "…" + num(kZetaMax / kBoundSlack) +
               ": not a mode";
      }
    }
    if (i < m.n_z) {
      if (std::string why = cancelling(m, i); !why.empty()) return why;
    }
  }
  // A real zero is a spring's k/d (docs/MATH.md §7.2): above its mode, never below the band.
  for (int r = 0; r < m.n_r; ++r) {
    if (m.tau(r) * omega_lo > kBandReach) {
      return "a real zero moved below the band, to " + num(hz(1.0 / m.tau(r))) + " Hz";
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
  std::vector<double> band_omega;  // ω of every line in the band
};

/// Step 1a: the band's lines with coherence ≥ min_coherence, weighted (docs/MATH.md §8).
GatedLines gate_lines(const Frf& frf, const Band& band, double min_coherence) {
  GatedLines out;
  for (std::size_t i = 0; i < frf.freq_hz.size(); ++i) {
    const double f = frf.freq_hz[i];
    if (!band.contains(f)) continue;
    ++out.in_band;
    out.band_omega.push_back(kTwoPi * f);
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

/// The lines the fits use, log|Ĝ| on them, the first and last line's ω, and the ω of
/// every line in the band (gated or not).
struct FitLines {
  std::vector<Line> lines;
  std::vector<double> y;
  double omega_lo = 0.0;
  double omega_hi = 0.0;
  std::vector<double> band_omega;

  FitLines(std::vector<Line> gated, std::vector<double> band)
      : lines(std::move(gated)),
        y(lines.size()),
        omega_lo(lines.front().omega),
        omega_hi(lines.back().omega),
        band_omega(std::move(band)) {
    for (std::size_t i = 0; i < lines.size(); ++i) y[i] = std::log(std::abs(lines[i].g));
  }
  /// n, the number of real log residuals (a real and an imaginary part per line).
  double n_res() const { return 2.0 * static_cast<double>(lines.size()); }
};

/// The lines of `all` the count search fits (docs/MATH.md §7.5): a line is kept when it lies a
/// 1/kSearchLinesPerDecade decade above the last one kept, or when log Ĝ has moved by more than
/// kSearchStep from it (a peak or notch keeps every line), and the last line always.
FitLines search_lines(const FitLines& all) {
  const double ratio = std::pow(10.0, 1.0 / kSearchLinesPerDecade);
  std::vector<Line> kept{all.lines.front()};
  for (std::size_t i = 1; i < all.lines.size(); ++i) {
    const Line& l = all.lines[i];
    if (l.omega >= kept.back().omega * ratio ||
        std::abs(l.log_g - kept.back().log_g) > kSearchStep || i + 1 == all.lines.size()) {
      kept.push_back(l);
    }
  }
  return {std::move(kept), all.band_omega};
}

/// Fits a candidate from its start model and records why it is rejected, if it is. The fit is
/// given up once it has been rejectable for kRejectedPatience accepted steps in a row.
void fit(Candidate& c, const FitLines& d) {
  int rejectable = 0;
  const detail::GiveUp give_up = [&](const Model& m) {
    rejectable = why_rejected(m, d.omega_lo, d.omega_hi).empty() ? 0 : rejectable + 1;
    return rejectable >= kRejectedPatience;
  };
  const auto [rss, iterations] = detail::levenberg_marquardt(c.model, d.lines, give_up);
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
                               bool weighted, const std::vector<Candidate>& more = {}) {
  const Candidate* flexible = nullptr;
  for (const auto* family : {&candidates, &more}) {
    for (const Candidate& c : *family) {
      if (c.rejected.empty() && (flexible == nullptr || c.rss <= flexible->rss)) flexible = &c;
    }
  }
  CriterionScale s;
  if (flexible == nullptr) return s;
  s.corr_length = correlation_length(flexible->model, d.lines);
  const double floor = weighted ? kMinWeightedDispersion : kRmsFloor * kRmsFloor;
  const auto params = static_cast<double>(flexible->model.theta.size());
  s.dispersion = std::max(floor, flexible->rss / (d.n_res() - params));
  return s;
}

/// The quasi-likelihood BIC RSS / (ĉ L) + p ln(n / L), p = 1 + 4m: n / L of the n residuals
/// are independent.
double bic(const Candidate& c, const CriterionScale& s, double n_res) {
  return c.rss / (s.dispersion * s.corr_length) +
         static_cast<double>(c.model.theta.size()) * std::log(n_res / s.corr_length);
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

/// Whether the phase rises across the minimum at line i, over the lines within a factor
/// 1 ± kNearMin of its ω (at least one line each side): a zero's signature. A valley between
/// two resonances, where there is no zero, has the phase falling (docs/MATH.md §7.2).
bool phase_rises(const std::vector<Line>& lines, std::size_t i) {
  const double w = lines[i].omega;
  std::size_t lo = i == 0 ? 0 : i - 1;
  while (lo > 0 && lines[lo - 1].omega >= w * (1.0 - kNearMin)) --lo;
  std::size_t hi = std::min(i + 1, lines.size() - 1);
  while (hi + 1 < lines.size() && lines[hi + 1].omega <= w * (1.0 + kNearMin)) ++hi;
  return std::arg(lines[hi].g / lines[lo].g) > 0.0;
}

/// The start of a non-collocated fit from a sequence of extrema: a pole at each maximum, a
/// zero at each minimum whose phase rises, and n_p − n_z real zeros above the band
/// (τ_r = 1/(2^(r+1) ω_hi)). An empty model when it would not have fewer zeros than poles.
Model noncollocated_start(const std::vector<Extremum>& seq, const FitLines& d) {
  Sections zeros;
  Sections poles;
  for (const Extremum& x : seq) {
    if (!x.is_max && !phase_rises(d.lines, x.index)) continue;
    const double zeta = half_power_zeta(d.lines, d.y, x);
    // The section's |G| extremum lies at ω_n √(1 − 2ζ²) (docs/MATH.md §7).
    const double w = d.lines[x.index].omega / std::sqrt(1.0 - 2.0 * zeta * zeta);
    (x.is_max ? poles : zeros).emplace_back(w, zeta);
  }
  if (zeros.size() >= poles.size()) return {};
  std::vector<double> taus;
  double tau = 1.0 / (kBandReach * d.omega_hi);
  for (std::size_t r = zeros.size(); r < poles.size(); ++r, tau /= kBandReach) taus.push_back(tau);
  Model m = detail::make_model(0.0, zeros, poles, taus);
  m.theta(0) = start_log_gain(m, d.lines);
  return m;
}

/// Step 2b (docs/MATH.md §7.2): for n_p = 1 … max_pairs, the least simplified extremum sequence
/// with n_p maxima, and one non-collocated fit from each that has fewer zeros than poles.
std::vector<Candidate> fit_noncollocated(const FitLines& d, int max_pairs) {
  const std::vector<std::vector<Extremum>> by_maxima =
      simplify_by_maxima(d.y, turning_points(d.y), max_pairs);
  std::vector<Candidate> out;
  for (const std::vector<Extremum>& seq : by_maxima) {
    if (seq.empty()) continue;
    Candidate c;
    c.noncollocated = true;
    c.model = noncollocated_start(seq, d);
    if (c.model.n_p == 0) continue;
    c.pairs = c.model.n_p;
    fit(c, d);
    out.push_back(std::move(c));
  }
  return out;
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

/// Step 3b: a non-collocated fit replaces the collocated family's choice when its BIC, on the
/// scale `all` of every fit, is lower, or when nothing of that family survived
/// (docs/MATH.md §7.2). Appends the account to sel.text.
void choose_family(Selection& sel, const std::vector<Candidate>& noncollocated,
                   const CriterionScale& all, const FitLines& d) {
  if (noncollocated.empty()) return;
  const double n_res = d.n_res();
  std::ostringstream t;
  t << "; non-collocated fits (n_z < n_p sections and n_p - n_z real zeros), BIC on the scale of "
       "every fit (L = "
    << num(all.corr_length) << ", c = " << num(all.dispersion) << "):";
  const Candidate* best = nullptr;
  double best_bic = std::numeric_limits<double>::infinity();
  for (const Candidate& c : noncollocated) {
    t << " n_z=" << c.model.n_z << " n_p=" << c.model.n_p << ": ";
    if (!c.rejected.empty()) {
      t << "rejected (" << c.rejected << ");";
      continue;
    }
    const double b = bic(c, all, n_res);
    t << "BIC " << num(b) << ", rms log error " << num(std::sqrt(c.rss / n_res)) << ", "
      << c.iterations << " iterations;";
    if (b < best_bic) std::tie(best, best_bic) = std::pair(&c, b);
  }
  const double collocated_bic =
      sel.best == nullptr ? std::numeric_limits<double>::infinity() : bic(*sel.best, all, n_res);
  if (best != nullptr && best_bic < collocated_bic) {
    t << " chosen n_z=" << best->model.n_z << " n_p=" << best->model.n_p;
    sel.best = best;
  } else if (sel.best != nullptr) {
    t << " none below the collocated choice (BIC " << num(collocated_bic) << ")";
  }
  sel.text += t.str();
}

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

/// A resonance close below the FRF's top line, where a swept excitation ends: the record stops
/// with the mode still ringing, and the estimate's lines there carry that end transient
/// (docs/MATH.md §7). Not for a periodic estimate or an exact response, which have none.
void add_excitation_end_warnings(const Frf& frf, Features& out) {
  const std::string estimator = find_meta(frf.metadata, "estimator").value_or("");
  if (estimator == "periodic" || estimator == "exact") return;
  const double top_hz = frf.freq_hz.back();
  for (const Section& r : out.resonances) {
    if (r.freq_hz * kEndMargin <= top_hz) continue;
    out.warnings.push_back("the resonance at " + num(r.freq_hz) + " Hz is within " +
                           num(kEndMargin) + "x of the top line, " + num(top_hz) +
                           " Hz: a sweep that ends there leaves the mode ringing at the "
                           "record's end, which biases this pair (docs/MATH.md §7); sweep to at "
                           "least 1.5x the highest resonance");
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

/// A section of the chosen fit: (ω, ζ), zero or pole, its index in the model, its evidence.
struct Found {
  double omega;
  double zeta;
  bool is_zero;
  int index;
  double evidence = 0.0;
};

/// Whether a gated line lies within max(ζ ω_n, kGapSpacings line spacings) of ω_n (kNotchReach
/// times that for a zero), the spacing that of the band's lines around ω_n (docs/MATH.md §7.4).
bool supported(const Found& f, const FitLines& d) {
  const std::vector<double>& b = d.band_omega;
  const auto j =
      std::clamp<std::ptrdiff_t>(std::lower_bound(b.begin(), b.end(), f.omega) - b.begin(), 1,
                                 static_cast<std::ptrdiff_t>(b.size()) - 1);
  const double spacing = b[static_cast<std::size_t>(j)] - b[static_cast<std::size_t>(j) - 1];
  const double h =
      (f.is_zero ? kNotchReach : 1.0) * std::max(f.zeta * f.omega, kGapSpacings * spacing);
  const auto it = std::lower_bound(d.lines.begin(), d.lines.end(), f.omega - h,
                                   [](const Line& l, double w) { return l.omega < w; });
  return it != d.lines.end() && it->omega <= f.omega + h;
}

/// The evidence of section f: ΔRSS/(ĉ L), the rise of the criterion's data term when f is
/// removed from the chosen fit and the rest refitted (docs/MATH.md §7.3).
double evidence(const Candidate& best, const Found& f, const FitLines& d, const CriterionScale& s) {
  const Model& m = best.model;
  Sections zeros;
  Sections poles;
  std::vector<double> taus;
  for (int i = 0; i < m.n_z; ++i) {
    if (!(f.is_zero && f.index == i)) zeros.emplace_back(m.omega_z(i), m.zeta_z(i));
  }
  for (int i = 0; i < m.n_p; ++i) {
    if (!(!f.is_zero && f.index == i)) poles.emplace_back(m.omega_p(i), m.zeta_p(i));
  }
  taus.reserve(static_cast<std::size_t>(m.n_r));
  for (int r = 0; r < m.n_r; ++r) taus.push_back(m.tau(r));
  Model without = detail::make_model(m.theta(0), zeros, poles, taus);
  const double rss = detail::levenberg_marquardt(without, d.lines).first;
  return std::max(0.0, rss - best.rss) / (s.dispersion * s.corr_length);
}

/// Where the evidence is measured (docs/MATH.md §7.5): on the search's lines and criterion
/// scale, from the reported fit's parameters, with its RSS on those lines; no lines, no evidence.
struct EvidenceBasis {
  Candidate best;
  const FitLines* lines = nullptr;
  CriterionScale scale;
};

/// The chosen fit's sections that the gated lines `d` support, sorted by frequency, with their
/// evidence on `basis`; a warning for each that lies in a gap of the lines.
std::vector<Found> found_sections(const Candidate& best, const FitLines& d,
                                  const EvidenceBasis& basis, std::vector<std::string>& warnings) {
  const Model& m = best.model;
  std::vector<Found> all;
  all.reserve(static_cast<std::size_t>(m.n_z) + static_cast<std::size_t>(m.n_p));
  for (int i = 0; i < m.n_z; ++i) all.push_back({m.omega_z(i), m.zeta_z(i), true, i});
  for (int i = 0; i < m.n_p; ++i) all.push_back({m.omega_p(i), m.zeta_p(i), false, i});
  std::sort(all.begin(), all.end(), [](const Found& a, const Found& b) {
    return std::pair(a.omega, a.zeta) < std::pair(b.omega, b.zeta);
  });
  std::vector<Found> kept;
  for (Found& f : all) {
    if (!supported(f, d)) {
      warnings.push_back(std::string("the ") + (f.is_zero ? "anti-resonance" : "resonance") +
                         " fitted at " + num(hz(f.omega)) + " Hz (zeta " + num(f.zeta) +
                         ") lies in a gap of the lines used: not reported");
      continue;
    }
    if (basis.lines != nullptr) f.evidence = evidence(basis.best, f, *basis.lines, basis.scale);
    kept.push_back(f);
  }
  return kept;
}

/// Fills the features' sections from `kept`, with the rank of their evidence (1: the most) if
/// `ranked`.
void add_sections(const std::vector<Found>& kept, bool ranked, Features& out) {
  std::vector<double> by_evidence;
  by_evidence.reserve(kept.size());
  for (const Found& f : kept) by_evidence.push_back(f.evidence);
  std::sort(by_evidence.begin(), by_evidence.end(), std::greater<>());
  for (const Found& f : kept) {
    Section sec = make_section(f.omega, f.zeta);
    sec.evidence = f.evidence;
    sec.evidence_rank =
        ranked ? static_cast<int>(std::find(by_evidence.begin(), by_evidence.end(), f.evidence) -
                                  by_evidence.begin() + 1)
               : 0;
    (f.is_zero ? out.anti_resonances : out.resonances).push_back(sec);
  }
}

/// The warning for a non-collocated fit.
std::string noncollocated_warning(const Model& m, const Features& out) {
  std::ostringstream w;
  w << "non-collocated FRF (collocated: false): " << out.anti_resonances.size()
    << " anti-resonances and " << out.resonances.size()
    << " resonances (a link-side output, docs/MATH.md §7.2)";
  if (m.n_r > 0) w << ", " << m.n_r << (m.n_r == 1 ? " real zero" : " real zeros") << " fitted";
  for (int r = 0; r < m.n_r; ++r) {
    if (m.tau(r) > 0.0) w << (r == 0 ? " at " : ", ") << num(hz(1.0 / m.tau(r))) << " Hz";
  }
  return w.str();
}

/// Step 4: the chosen fit's sections, gains and error, and the warnings about it.
void report(const Candidate& best, const std::vector<Candidate>& candidates, const FitLines& d,
            const EvidenceBasis& basis, Features& out) {
  const Model& m = best.model;
  double ratio = 1.0;
  for (int p = 0; p < m.paired(); ++p) {
    ratio *= (m.omega_p(p) * m.omega_p(p)) / (m.omega_z(p) * m.omega_z(p));
  }
  std::vector<std::string> gaps;
  add_sections(found_sections(best, d, basis, gaps), basis.lines != nullptr, out);
  const double j_tot = std::exp(m.theta(0));
  out.dc_gain = 1.0 / j_tot;
  // With fewer zeros than poles |G| falls off above the last pole: its limit is 0.
  out.hf_gain = best.noncollocated ? 0.0 : ratio / j_tot;
  out.rms_log_error = std::sqrt(best.rss / d.n_res());
  out.status = Features::Status::ok;

  Sections zeros;
  Sections poles;
  for (const Section& z : out.anti_resonances) zeros.emplace_back(z.omega_rad_s, z.zeta);
  for (const Section& p : out.resonances) poles.emplace_back(p.omega_rad_s, p.zeta);
  out.collocated = zeros.size() == poles.size() && interlaced(zeros, poles);
  for (const std::string& note : best.picks.notes) out.warnings.push_back(note);
  if (best.picks.pole_first) {
    out.warnings.emplace_back(
        "the lowest extremum in the band is a maximum: the band starts above an "
        "anti-resonance, or the plant is not collocated");
  }
  if (best.noncollocated) {
    out.warnings.push_back(noncollocated_warning(m, out));
  } else if (!interlaced(zeros, poles)) {
    out.warnings.push_back(interlacing_warning(zeros, poles));
  }
  add_close_pair_warnings(zeros, poles, out.warnings);
  if (!best.noncollocated) add_count_warnings(best, candidates, out.warnings);
  out.warnings.insert(out.warnings.end(), gaps.begin(), gaps.end());
}

/// Every fit of steps 2–3 and the choice among them.
struct Fits {
  std::vector<Candidate> collocated;
  std::vector<Candidate> noncollocated;
  CriterionScale scale;  // of every fit
  Selection selection;   // points into the two families
};

/// Steps 2–3: the collocated family chosen as by select_count, on its own scale, then the
/// non-collocated family against it (choose_family).
void run_fits(const FitLines& d, int max_pairs, bool weighted, Fits& f) {
  f.collocated = fit_picked_counts(d, max_pairs);
  // The criterion's scale from the pick-started fits, then their BIC and the fits beyond them.
  const CriterionScale scale = criterion_scale(f.collocated, d, weighted);
  for (Candidate& c : f.collocated) c.bic = bic(c, scale, d.n_res());
  add_pairs_beyond_picks(f.collocated, d, scale, max_pairs);
  f.noncollocated = fit_noncollocated(d, max_pairs);
  f.scale = criterion_scale(f.collocated, d, weighted, f.noncollocated);
  if (f.collocated.empty() && f.noncollocated.empty()) return;
  f.selection = select_count(f.collocated, scale, d);
  choose_family(f.selection, f.noncollocated, f.scale, d);
}

/// The chosen fit refitted on all the gated lines (docs/MATH.md §7.5), or, if that fit would be
/// rejected, the search's model with its RSS on them.
Candidate on_all_lines(const Candidate& chosen, const FitLines& all) {
  Candidate c = chosen;
  fit(c, all);
  if (c.rejected.empty()) return c;
  c = chosen;
  Eigen::VectorXd r;
  detail::residuals(c.model, all.lines, r, nullptr);
  c.rss = r.squaredNorm();
  return c;
}

/// The evidence's basis for the reported fit `best`: the search's lines `d` and `scale`, and
/// `best`'s RSS on them; none unless `with_evidence`.
EvidenceBasis evidence_basis(const Candidate& best, const FitLines& d, const CriterionScale& scale,
                             bool with_evidence) {
  if (!with_evidence) return {};
  EvidenceBasis basis{.best = best, .lines = &d, .scale = scale};
  Eigen::VectorXd r;
  detail::residuals(best.model, d.lines, r, nullptr);
  basis.best.rss = r.squaredNorm();
  return basis;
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
  const FitLines all(std::move(gated.lines), std::move(gated.band_omega));
  const FitLines d = search_lines(all);
  Fits fits;
  run_fits(d, options.max_pairs, !frf.coherence.empty(), fits);
  if (fits.collocated.empty() && fits.noncollocated.empty()) {
    out.message = none + "|G| has no local minimum and maximum on the " +
                  std::to_string(all.lines.size()) + " lines used";
    return out;
  }
  out.model_selection = fits.selection.text;
  if (fits.selection.best == nullptr) {
    const Candidate& last =
        fits.collocated.empty() ? fits.noncollocated.back() : fits.collocated.back();
    out.message = none + "every fit was rejected as spurious (" + last.rejected + ")";
    return out;
  }
  const Candidate best = on_all_lines(*fits.selection.best, all);
  report(best, fits.collocated, all, evidence_basis(best, d, fits.scale, options.evidence), out);
  if (!frf.coherence.empty()) add_coherence_warnings(frf, band, options.min_coherence, out);
  add_excitation_end_warnings(frf, out);
  if (best.noncollocated) {
    out.message =
        "non-collocated (collocated: false): " + std::to_string(out.anti_resonances.size()) +
        " anti-resonances and " + std::to_string(out.resonances.size()) + " resonances in " +
        band_name + " (chosen by BIC), rms log error " + num(out.rms_log_error);
  } else {
    out.message = std::to_string(best.pairs) + (best.pairs == 1 ? " pair" : " pairs") + " in " +
                  band_name + " (chosen by BIC), rms log error " + num(out.rms_log_error);
  }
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
  j["collocated"] = f.collocated;
  auto sections = [](const std::vector<Section>& list) {
    nlohmann::ordered_json a = nlohmann::ordered_json::array();
    for (const Section& s : list) {
      nlohmann::ordered_json e;
      e["omega_rad_s"] = s.omega_rad_s;
      e["freq_hz"] = s.freq_hz;
      e["zeta"] = s.zeta;
      if (std::isfinite(s.peak_freq_hz)) e["peak_freq_hz"] = s.peak_freq_hz;
      e["evidence"] = s.evidence;
      e["evidence_rank"] = s.evidence_rank;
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
