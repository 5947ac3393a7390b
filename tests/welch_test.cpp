// SPDX-License-Identifier: GPL-3.0-or-later
#include "frf/welch.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <complex>
#include <cstdint>
#include <functional>
#include <numbers>
#include <span>
#include <string>
#include <thread>
#include <vector>

#include "frf/error.hpp"
#include "frf/lpm.hpp"
#include "frf/metadata.hpp"
#include "test_signals.hpp"

namespace {

using cd = std::complex<double>;
using frfkit::test::dtft;
using frfkit::test::fir;
using frfkit::test::Rng;
using frfkit::test::white;
constexpr double kPi = std::numbers::pi;

// The deterministic signal of the SciPy comparisons (N = 4096, fs = 1000): a sine/cosine mix,
// an offset, a ramp and two Weyl sequences as pseudo-noise; y a first-order IIR of u plus noise.
// The generating Python (numpy 1.24, scipy 1.10):
//   import numpy as np, scipy.signal as sg
//   N = 4096; fs = 1000.0; k = np.arange(N, dtype=float)
//   p = k * 0.6180339887498949; p = p - np.floor(p) - 0.5
//   q = k * 0.7548776662466927; q = q - np.floor(q) - 0.5
//   u = np.sin(0.05*k) + 0.5*np.cos(0.31*k + 0.2) + 0.3*np.sin(1.7*k) + 0.2*p + 1.5 + 1e-4*k
//   y = np.zeros(N); pu = 0.0; py = 0.0
//   for i in range(N):
//       y[i] = 0.8*py + 0.3*u[i] - 0.1*pu + 0.05*q[i]; py = y[i]; pu = u[i]
//   kw = dict(fs=fs, window='hann', nperseg=256, noverlap=128, detrend='constant')  # or 'linear'
//   f, Puy = sg.csd(u, y, **kw); _, Puu = sg.welch(u, **kw); _, Pyy = sg.welch(y, **kw)
//   _, C = sg.coherence(u, y, **kw)
//   for l in [1, 5, 17, 64, 127]: print(l, Puu[l], Pyy[l], Puy[l], Puy[l] / Puu[l], C[l])
struct Deterministic {
  std::vector<double> u, y;
};
Deterministic deterministic_signal() {
  constexpr std::size_t n = 4096;
  Deterministic s{std::vector<double>(n), std::vector<double>(n)};
  double pu = 0.0;
  double py = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    const auto k = static_cast<double>(i);
    double p = k * 0.6180339887498949;
    p = p - std::floor(p) - 0.5;
    double q = k * 0.7548776662466927;
    q = q - std::floor(q) - 0.5;
    s.u[i] = std::sin(0.05 * k) + 0.5 * std::cos(0.31 * k + 0.2) + 0.3 * std::sin(1.7 * k) +
             0.2 * p + 1.5 + 1e-4 * k;
    s.y[i] = 0.8 * py + 0.3 * s.u[i] - 0.1 * pu + 0.05 * q;
    py = s.y[i];
    pu = s.u[i];
  }
  return s;
}

struct ScipyLine {
  std::size_t k;
  double puu, pyy, puy_re, puy_im, h1_re, h1_im, coherence;
};

void expect_rel(double actual, double expected, double rel, const char* what) {
  EXPECT_NEAR(actual, expected, rel * std::abs(expected)) << what;
}

void expect_matches_scipy(frf::Detrend detrend, const std::vector<ScipyLine>& ref) {
  const Deterministic s = deterministic_signal();
  frf::WelchSpectra w(1000.0, {.segment_samples = 256, .overlap = 0.5, .detrend = detrend},
                      s.u.size());
  w.add_record(s.u, s.y);
  EXPECT_EQ(w.averages(), 31U);  // (4096 − 256) / 128 + 1
  const std::vector<double> suu = w.Suu();
  const std::vector<double> syy = w.Syy();
  const std::vector<cd> suy = w.Suy();
  const frf::Frf h = frf::estimate_frf(w, frf::Estimator::h1);
  ASSERT_EQ(h.freq_hz.size(), 127U);  // lines 1 … 127 of 0 … 128
  for (const ScipyLine& r : ref) {
    SCOPED_TRACE("line " + std::to_string(r.k));
    constexpr double rel = 1e-11;
    expect_rel(suu[r.k], r.puu, rel, "Suu");
    expect_rel(syy[r.k], r.pyy, rel, "Syy");
    expect_rel(suy[r.k].real(), r.puy_re, rel, "Re Suy");
    expect_rel(suy[r.k].imag(), r.puy_im, rel, "Im Suy");
    EXPECT_DOUBLE_EQ(h.freq_hz[r.k - 1], 1000.0 * static_cast<double>(r.k) / 256.0);
    expect_rel(h.G[r.k - 1].real(), r.h1_re, rel, "Re H1");
    expect_rel(h.G[r.k - 1].imag(), r.h1_im, rel, "Im H1");
    expect_rel(h.coherence[r.k - 1], r.coherence, rel, "coherence");
  }
}

}  // namespace

// ---------------------------------------------------------------------------------------------
// Windows and names

TEST(WindowTest, PeriodicShapesMatchScipyGetWindow) {
  // [repr(v) for v in scipy.signal.get_window(name, 16)[[0, 1, 3, 8, 13]]]
  const std::vector<std::size_t> at = {0, 1, 3, 8, 13};
  const std::vector<std::pair<frf::Window, std::vector<double>>> cases = {
      {frf::Window::hann,
       {0.0, 0.038060233744356686, 0.30865828381745514, 1.0, 0.3086582838174549}},
      {frf::Window::hamming,
       {0.08000000000000007, 0.11501541504480822, 0.36396562111205877, 1.0, 0.36396562111205855}},
      {frf::Window::flattop,
       {-0.0004210510000000013, -0.005268058476261539, -0.06269683377894208, 1.000000003,
        -0.06269683377894207}},
      {frf::Window::rectangular, {1.0, 1.0, 1.0, 1.0, 1.0}},
  };
  for (const auto& [window, expected] : cases) {
    SCOPED_TRACE(std::string(frf::to_string(window)));
    const std::vector<double> w = frf::window_values(window, 16);
    ASSERT_EQ(w.size(), 16U);
    for (std::size_t i = 0; i < at.size(); ++i) EXPECT_NEAR(w[at[i]], expected[i], 1e-15);
  }
}

TEST(WindowTest, NamesRoundTripAndUnknownNamesAreRejected) {
  for (frf::Window w :
       {frf::Window::hann, frf::Window::hamming, frf::Window::flattop, frf::Window::rectangular}) {
    EXPECT_EQ(frf::window_from_string(frf::to_string(w)), w);
  }
  EXPECT_EQ(frf::to_string(frf::Window::rectangular), "rectangular");
  EXPECT_FALSE(frf::window_from_string("boxcar"));
  EXPECT_FALSE(frf::window_from_string("Hann"));
  for (frf::Detrend d : {frf::Detrend::none, frf::Detrend::mean, frf::Detrend::linear}) {
    EXPECT_EQ(frf::detrend_from_string(frf::to_string(d)), d);
  }
  EXPECT_EQ(frf::to_string(frf::Detrend::mean), "mean");
  EXPECT_FALSE(frf::detrend_from_string("constant"));
}

TEST(EstimatorTest, NamesRoundTripAndDftAndLpmAreNotWelchEstimators) {
  for (frf::Estimator e :
       {frf::Estimator::h1, frf::Estimator::h2, frf::Estimator::hv, frf::Estimator::closed_loop}) {
    EXPECT_EQ(frf::estimator_from_string(frf::to_string(e)), e);
  }
  EXPECT_EQ(frf::to_string(frf::Estimator::closed_loop), "closed_loop");
  EXPECT_FALSE(frf::estimator_from_string("dft"));
  EXPECT_FALSE(frf::estimator_from_string("lpm"));
  EXPECT_FALSE(frf::estimator_from_string("H1"));
}

// ---------------------------------------------------------------------------------------------
// Against SciPy

TEST(WelchScipyTest, HannMeanDetrendMatchesScipyCsdWelchAndCoherence) {
  expect_matches_scipy(
      frf::Detrend::mean,
      {
          {1, 0.01829468020908945, 0.017499551224633432, 0.017633253235034445,
           -0.003024881759087915, 0.9638459395575341, -0.1653421499865871, 0.999790209514187},
          {5, 8.655966938781444e-07, 2.673851006712994e-05, 6.163593229134201e-07,
           -4.962405812920768e-07, 0.7120629356287593, -0.5732930645434463, 0.027053785370221507},
          {17, 6.753260665952594e-07, 2.736767769580051e-07, 2.765915847353515e-07,
           -2.3504242043012562e-07, 0.40956746439512165, -0.34804286707770854, 0.712839993560751},
          {64, 3.245765249191641e-07, 1.4427065906050976e-06, 1.1650736991492861e-07,
           8.38568326383601e-09, 0.35895192957637584, 0.025835766360258087, 0.029137730476975675},
          {127, 7.346293011465534e-07, 9.174418105510934e-08, 1.695015766170324e-07,
           9.061181273299115e-09, 0.23073075951706154, 0.012334358647493524, 0.4275038582362259},
      });
}

TEST(WelchScipyTest, DcAndNyquistLinesAreNotDoubledAsInScipy) {
  // kw as above (hann, 'constant'); _, Puu = sg.welch(u, **kw); _, Pyy = sg.welch(y, **kw)
  // print(repr(Puu[0]), repr(Puu[128]), repr(Pyy[0]), repr(Pyy[128]))
  const Deterministic s = deterministic_signal();
  frf::WelchSpectra w(1000.0, {.segment_samples = 256}, s.u.size());
  w.add_record(s.u, s.y);
  // The DC line is what the window leaves of a removed mean: a cancellation, so 1e-9.
  expect_rel(w.Suu()[0], 5.5208586171057925e-05, 1e-9, "Suu DC");
  expect_rel(w.Syy()[0], 4.720686249948319e-05, 1e-9, "Syy DC");
  expect_rel(w.Suu()[128], 8.34866258136691e-08, 1e-11, "Suu Nyquist");
  expect_rel(w.Syy()[128], 1.0279232784117395e-08, 1e-11, "Syy Nyquist");
}

TEST(WelchScipyTest, LinearDetrendMatchesScipyLinear) {
  // As above with detrend='linear'.
  expect_matches_scipy(
      frf::Detrend::linear,
      {
          {1, 0.03034721655369485, 0.029009389303058953, 0.029274427509248933,
           -0.0044253976029778545, 0.964649507721811, -0.14582548600949205, 0.9957085804225628},
          {5, 1.5396069952625443e-06, 2.7376043078135457e-05, 1.229841910540691e-06,
           -5.683171719912143e-07, 0.7988024959129066, -0.3691313262020487, 0.04354845788765155},
          {17, 6.75449090569476e-07, 2.7416997022660394e-07, 2.769177788958407e-07,
           -2.3492923597595872e-07, 0.4099757964917375, -0.3478119065611417, 0.7121158173374255},
          {64, 3.2459052378618333e-07, 1.4427193313195113e-06, 1.1651905693068806e-07,
           8.381311232285978e-09, 0.3589724541910606, 0.02582118274594787, 0.029141875542045653},
          {127, 7.34629304172718e-07, 9.174418882207853e-08, 1.695015886419532e-07,
           9.06125853131338e-09, 0.2307307749353024, 0.012334463762669336, 0.42750390154065776},
      });
}

TEST(WelchScipyTest, HammingFlattopAndRectangularSegmentsMatchScipy) {
  // kw = dict(fs=fs, window=w, nperseg=256, noverlap=128, detrend='constant') for w in
  // 'hamming', 'flattop', 'boxcar'; _, Puy = sg.csd(u, y, **kw); _, Puu = sg.welch(u, **kw)
  // printed at lines 5 and 64: (Puu, Re Puy, Im Puy).
  struct Ref {
    frf::Window window;
    std::size_t k;
    double puu, re, im;
  };
  const std::vector<Ref> refs = {
      {frf::Window::hamming, 5, 1.5923744741203794e-06, 1.225952481859157e-06,
       -5.332400243746384e-07},
      {frf::Window::hamming, 64, 6.109929781786784e-07, 1.691004534411235e-07,
       -5.002216790072846e-08},
      {frf::Window::flattop, 5, 0.0014472308488313406, 0.0013943431260321252,
       -0.00023941659626798236},
      {frf::Window::flattop, 64, 4.6499016926176326e-07, 1.706314734342157e-07,
       5.8469837982653203e-08},
      {frf::Window::rectangular, 5, 8.338087070522979e-05, 5.8555508521620704e-05,
       -1.4219586858497294e-05},
      {frf::Window::rectangular, 64, 2.603655771977896e-05, 5.870675846361834e-06,
       -1.5805064645625733e-06},
  };
  const Deterministic s = deterministic_signal();
  for (const Ref& r : refs) {
    SCOPED_TRACE(std::string(frf::to_string(r.window)) + " line " + std::to_string(r.k));
    frf::WelchSpectra w(1000.0, {.segment_samples = 256, .window = r.window}, s.u.size());
    w.add_record(s.u, s.y);
    expect_rel(w.Suu()[r.k], r.puu, 1e-11, "Suu");
    expect_rel(w.Suy()[r.k].real(), r.re, 1e-11, "Re Suy");
    expect_rel(w.Suy()[r.k].imag(), r.im, 1e-11, "Im Suy");
  }
}

TEST(WelchScipyTest, DefaultSegmentIsTheLongestPowerOfTwoWithinAQuarterOfTheRecord) {
  EXPECT_EQ(frf::WelchOptions{}.resolved_segment_samples(5000), 1024U);
  EXPECT_EQ(frf::WelchOptions{}.resolved_segment_samples(4096), 1024U);
  EXPECT_EQ(frf::WelchOptions{}.resolved_segment_samples(4095), 512U);
  EXPECT_EQ(frf::WelchOptions{.segment_samples = 300}.resolved_segment_samples(5000), 300U);
  const frf::WelchSpectra w(200.0, {}, 5000);
  EXPECT_EQ(w.segment_samples(), 1024U);
  const std::vector<double> f = w.freq_hz();
  ASSERT_EQ(f.size(), 513U);
  EXPECT_EQ(f.front(), 0.0);
  EXPECT_DOUBLE_EQ(f[1], 200.0 / 1024.0);
  EXPECT_DOUBLE_EQ(f.back(), 100.0);
}

// ---------------------------------------------------------------------------------------------
// A known FIR filter

TEST(WelchFirTest, PeriodicNoiseThroughAnFirGivesItsExactDtftAndEqualEstimators) {
  // u periodic in the segment length, y its circular (steady-state) FIR output: every
  // rectangular segment then holds Y_k = H(e^{jω_k}) U_k exactly, so H1 = H2 = Hv = DTFT and
  // γ² = 1 up to rounding.
  const std::vector<double> b = {0.5, 1.0, -0.3, 0.2, 0.05};
  constexpr std::size_t n = 256;
  const std::vector<double> period = white(n, 11);
  const std::vector<double> y_period = fir(b, period, /*circular=*/true);
  std::vector<double> u;
  std::vector<double> y;
  for (int rep = 0; rep < 16; ++rep) {
    u.insert(u.end(), period.begin(), period.end());
    y.insert(y.end(), y_period.begin(), y_period.end());
  }
  frf::WelchSpectra w(
      1000.0, {.segment_samples = n, .overlap = 0.0, .window = frf::Window::rectangular}, u.size());
  w.add_record(u, y);
  EXPECT_EQ(w.averages(), 16U);
  const frf::Frf h1 = frf::estimate_frf(w, frf::Estimator::h1);
  const frf::Frf h2 = frf::estimate_frf(w, frf::Estimator::h2);
  const frf::Frf hv = frf::estimate_frf(w, frf::Estimator::hv);
  ASSERT_EQ(h1.G.size(), n / 2 - 1);
  for (std::size_t i = 0; i < h1.G.size(); ++i) {
    const cd exact = dtft(b, h1.freq_hz[i], 1000.0);
    SCOPED_TRACE("f = " + std::to_string(h1.freq_hz[i]));
    EXPECT_LT(std::abs(h1.G[i] - exact), 1e-12 * std::abs(exact));
    EXPECT_LT(std::abs(h2.G[i] - h1.G[i]), 1e-12 * std::abs(exact));
    EXPECT_LT(std::abs(hv.G[i] - h1.G[i]), 1e-12 * std::abs(exact));
    EXPECT_NEAR(h1.coherence[i], 1.0, 1e-12);
    EXPECT_LT(h1.std_re[i], 1e-5 * std::abs(exact));
  }
}

TEST(WelchFirTest, WhiteNoiseThroughAnFirMatchesItsDtftWithinTheLeakageBound) {
  // Hann segments of an aperiodic record: E[H1] = Σ b_i ρ_i e^{−jωi} with ρ_i the window's
  // normalised autocorrelation at lag i, so |H1 − H| ≤ Σ |b_i| (1 − ρ_i) plus the random
  // part left by the segment edges (reported as std, coherence just below 1).
  const std::vector<double> b = {0.5, 1.0, -0.3, 0.2, 0.05};
  constexpr std::size_t n = 256;
  const std::vector<double> u = white(1 << 16, 12);
  const std::vector<double> y = fir(b, u);
  frf::WelchSpectra w(1000.0, {.segment_samples = n}, u.size());
  w.add_record(u, y);
  const std::vector<double> win = frf::window_values(frf::Window::hann, n);
  double r0 = 0.0;
  for (double v : win) r0 += v * v;
  double leak = 0.0;
  for (std::size_t i = 0; i < b.size(); ++i) {
    double ri = 0.0;
    for (std::size_t j = i; j < n; ++j) ri += win[j] * win[j - i];
    leak += std::abs(b[i]) * (1.0 - ri / r0);
  }
  ASSERT_GT(leak, 0.0);
  ASSERT_LT(leak, 1e-2);
  const frf::Frf h1 = frf::estimate_frf(w, frf::Estimator::h1);
  double worst = 0.0;
  for (std::size_t i = 0; i < h1.G.size(); ++i) {
    const cd exact = dtft(b, h1.freq_hz[i], 1000.0);
    SCOPED_TRACE("f = " + std::to_string(h1.freq_hz[i]));
    EXPECT_LT(std::abs(h1.G[i] - exact), leak + 6.0 * h1.std_re[i]);
    EXPECT_GT(h1.coherence[i], 0.99);
    worst = std::max(worst, std::abs(h1.G[i] - exact));
  }
  EXPECT_GT(worst, 1e-6);  // not exact: this is the leaky case
}

TEST(WelchFirTest, OutputNoiseLeavesH1UnbiasedAndOrdersH1HvH2) {
  const std::vector<double> b = {0.5, 1.0, -0.3, 0.2, 0.05};
  const std::vector<double> u = white(1 << 16, 21);
  std::vector<double> y = fir(b, u);
  const std::vector<double> e = white(y.size(), 22, 0.4);
  for (std::size_t k = 0; k < y.size(); ++k) y[k] += e[k];
  frf::WelchSpectra w(1000.0, {.segment_samples = 256}, u.size());
  w.add_record(u, y);
  const frf::Frf h1 = frf::estimate_frf(w, frf::Estimator::h1);
  const frf::Frf h2 = frf::estimate_frf(w, frf::Estimator::h2);
  const frf::Frf hv = frf::estimate_frf(w, frf::Estimator::hv);
  double bias_h1 = 0.0;
  double bias_h2 = 0.0;
  double expected_h2 = 0.0;
  for (std::size_t i = 0; i < h1.G.size(); ++i) {
    const cd exact = dtft(b, h1.freq_hz[i], 1000.0);
    SCOPED_TRACE("f = " + std::to_string(h1.freq_hz[i]));
    EXPECT_LE(std::abs(h1.G[i]), std::abs(hv.G[i]) * (1.0 + 1e-12));
    EXPECT_LE(std::abs(hv.G[i]), std::abs(h2.G[i]) * (1.0 + 1e-12));
    EXPECT_EQ(h1.coherence, h2.coherence);
    bias_h1 += std::abs(h1.G[i]) / std::abs(exact) - 1.0;
    bias_h2 += std::abs(h2.G[i]) / std::abs(exact) - 1.0;
    expected_h2 += 0.16 / std::norm(exact);  // H2 → H (1 + Svv / (|H|² Suu)), Suu = 1, Svv = 0.16
  }
  const auto lines = static_cast<double>(h1.G.size());
  // The per-line random error of |H1| is ~ 0.4 / |H| / √(2·511); its mean over 127 lines ~1e-3.
  EXPECT_LT(std::abs(bias_h1 / lines), 5e-3);
  EXPECT_NEAR(bias_h2 / lines, expected_h2 / lines, 0.1 * expected_h2 / lines);
  EXPECT_GT(bias_h2 / lines, 0.1);
}

// ---------------------------------------------------------------------------------------------
// Closed loop

TEST(WelchClosedLoopTest, H1IsBiasedWhileSrySruRecoversThePlant) {
  // Plant y_{k+1} = a y_k + b u_k, P(z) = b z⁻¹ / (1 − a z⁻¹); controller u = r − K (y + v);
  // logged output y + v. With white r (σ² = 1) and v (σ² = 1), H1 → (P − K) / (1 + K²).
  constexpr double a = 0.9;
  constexpr double bp = 0.5;
  constexpr double K = 0.8;
  constexpr std::size_t n = 1 << 16;
  const std::vector<double> r = white(n, 31);
  const std::vector<double> v = white(n, 32);
  std::vector<double> u(n);
  std::vector<double> y_log(n);
  double y = 0.0;
  for (std::size_t k = 0; k < n; ++k) {
    y_log[k] = y + v[k];
    u[k] = r[k] - K * y_log[k];
    y = a * y + bp * u[k];
  }
  frf::WelchSpectra w(1000.0, {.segment_samples = 256}, n);
  w.add_record(u, y_log, r);
  ASSERT_TRUE(w.has_reference());
  const frf::Frf cl = frf::estimate_frf(w, frf::Estimator::closed_loop);
  const frf::Frf h1 = frf::estimate_frf(w, frf::Estimator::h1);
  EXPECT_EQ(cl.metadata.front().second, "closed_loop");
  double z_cl = 0.0;
  double z_h1_plant = 0.0;
  double z_h1_limit = 0.0;
  for (std::size_t i = 0; i < cl.G.size(); ++i) {
    const cd z1 = std::polar(1.0, -2.0 * kPi * cl.freq_hz[i] / 1000.0);
    const cd plant = bp * z1 / (1.0 - a * z1);
    const cd limit = (plant - K) / (1.0 + K * K);
    SCOPED_TRACE("f = " + std::to_string(cl.freq_hz[i]));
    EXPECT_LT(std::abs(cl.G[i] - plant), 6.0 * cl.std_re[i]);
    z_cl += std::norm(cl.G[i] - plant) / (2.0 * cl.std_re[i] * cl.std_re[i]);
    z_h1_plant += std::norm(h1.G[i] - plant) / (2.0 * h1.std_re[i] * h1.std_re[i]);
    z_h1_limit += std::norm(h1.G[i] - limit) / (2.0 * h1.std_re[i] * h1.std_re[i]);
  }
  const auto lines = static_cast<double>(cl.G.size());
  // Mean squared normalised error: ≈ 1 when the reported std is right and there is no bias.
  EXPECT_GT(z_cl / lines, 0.6);
  EXPECT_LT(z_cl / lines, 1.6);
  EXPECT_GT(z_h1_plant / lines, 100.0);
  EXPECT_LT(z_h1_limit / lines, 2.0);
}

// ---------------------------------------------------------------------------------------------
// Several records

TEST(WelchRecordsTest, SeveralRecordsEqualOneLongRecordSplitAtSegmentBoundaries) {
  const std::vector<double> b = {0.5, 1.0, -0.3};
  const std::vector<double> u = white(10000, 41);
  const std::vector<double> y = fir(b, u);
  const std::vector<double> r = white(10000, 42);
  for (double overlap : {0.0, 0.5}) {
    SCOPED_TRACE("overlap " + std::to_string(overlap));
    constexpr std::size_t n = 512;
    const auto step = static_cast<std::size_t>(static_cast<double>(n) * (1.0 - overlap));
    const frf::WelchOptions o{.segment_samples = n, .overlap = overlap};
    frf::WelchSpectra whole(1000.0, o, u.size());
    whole.add_record(u, y, r);
    // Record 1 holds segments 0 … 6, record 2 starts where segment 7 starts.
    const std::size_t end1 = 6 * step + n;
    const std::size_t start2 = 7 * step;
    const std::span<const double> us(u);
    const std::span<const double> ys(y);
    const std::span<const double> rs(r);
    frf::WelchSpectra split(1000.0, o, u.size() - start2);
    split.add_record(us.first(end1), ys.first(end1), rs.first(end1));
    const std::size_t first = split.averages();
    EXPECT_EQ(first, 7U);
    split.add_record(us.subspan(start2), ys.subspan(start2), rs.subspan(start2));
    EXPECT_EQ(split.averages(), whole.averages());
    EXPECT_EQ(whole.averages(), (u.size() - n) / step + 1);
    const auto same = [](const auto& x, const auto& z) {
      ASSERT_EQ(x.size(), z.size());
      for (std::size_t k = 0; k < x.size(); ++k) {
        EXPECT_LE(std::abs(x[k] - z[k]), 1e-13 * std::abs(z[k])) << "line " << k;
      }
    };
    same(split.Suu(), whole.Suu());
    same(split.Syy(), whole.Syy());
    same(split.Suy(), whole.Suy());
    same(split.Srr(), whole.Srr());
    same(split.Sru(), whole.Sru());
    same(split.Sry(), whole.Sry());
  }
}

// ---------------------------------------------------------------------------------------------
// The reported standard deviation

TEST(WelchStdTest, ScatterOfH1Over200NoisyRepeatsMatchesTheReportedStd) {
  const std::vector<double> b = {0.5, 1.0, -0.3, 0.2, 0.05};
  constexpr int repeats = 200;
  constexpr std::size_t n = 256;
  constexpr std::size_t record = 4096;  // 31 averages, Hann, 50 % overlap
  std::vector<std::vector<double>> mag(repeats);
  std::vector<std::vector<cd>> G(repeats);
  std::vector<double> mean_std;
  for (int rep = 0; rep < repeats; ++rep) {
    const auto seed = 1000 + static_cast<std::uint64_t>(rep);
    const std::vector<double> u = white(record, seed);
    std::vector<double> y = fir(b, u);
    const std::vector<double> e = white(record, seed + 5000, 0.5);
    for (std::size_t k = 0; k < record; ++k) y[k] += e[k];
    frf::WelchSpectra w(1000.0, {.segment_samples = n}, record);
    w.add_record(u, y);
    const frf::Frf h = frf::estimate_frf(w, frf::Estimator::h1);
    if (mean_std.empty()) mean_std.assign(h.G.size(), 0.0);
    for (std::size_t i = 0; i < h.G.size(); ++i) {
      mag[rep].push_back(std::abs(h.G[i]));
      G[rep].push_back(h.G[i]);
      mean_std[i] += h.std_re[i] * h.std_re[i] / repeats;
    }
  }
  for (std::size_t i = 4; i < mean_std.size(); i += 8) {
    double m = 0.0;
    cd mc = 0.0;
    for (int rep = 0; rep < repeats; ++rep) {
      m += mag[rep][i] / repeats;
      mc += G[rep][i] / static_cast<double>(repeats);
    }
    double var = 0.0;
    double var_re = 0.0;
    double var_im = 0.0;
    for (int rep = 0; rep < repeats; ++rep) {
      var += (mag[rep][i] - m) * (mag[rep][i] - m) / (repeats - 1);
      var_re += std::pow(G[rep][i].real() - mc.real(), 2) / (repeats - 1);
      var_im += std::pow(G[rep][i].imag() - mc.imag(), 2) / (repeats - 1);
    }
    const double reported = std::sqrt(mean_std[i]);
    SCOPED_TRACE("line " + std::to_string(i + 1) + ": scatter " + std::to_string(std::sqrt(var)) +
                 ", reported " + std::to_string(reported));
    EXPECT_NEAR(std::sqrt(var) / reported, 1.0, 0.25);
    EXPECT_NEAR(std::sqrt(var_re) / reported, 1.0, 0.25);
    EXPECT_NEAR(std::sqrt(var_im) / reported, 1.0, 0.25);
  }
}

// ---------------------------------------------------------------------------------------------
// The single-record DFT ratio

TEST(WelchDftTest, RatioOfDftsIsExactForAPeriodicRecordOnTheBandOnly) {
  const std::vector<double> b = {0.5, 1.0, -0.3, 0.2};
  const std::vector<double> u = white(1000, 51);
  const std::vector<double> y = fir(b, u, /*circular=*/true);
  const frf::Frf h = frf::dft_frf(u, y, 1000.0, 10.0, 20.0);  // lines every 1 Hz
  ASSERT_EQ(h.freq_hz.size(), 11U);
  EXPECT_DOUBLE_EQ(h.freq_hz.front(), 10.0);
  EXPECT_DOUBLE_EQ(h.freq_hz.back(), 20.0);
  for (std::size_t i = 0; i < h.G.size(); ++i) {
    const cd exact = dtft(b, h.freq_hz[i], 1000.0);
    EXPECT_LT(std::abs(h.G[i] - exact), 1e-12 * std::abs(exact)) << h.freq_hz[i];
  }
  EXPECT_TRUE(h.coherence.empty());
  EXPECT_TRUE(h.std_re.empty());
  EXPECT_EQ(frf::find_meta(h.metadata, "estimator"), "dft");
  EXPECT_EQ(frf::find_meta(h.metadata, "window"), "rectangular");
  EXPECT_EQ(frf::find_meta(h.metadata, "segment_samples"), "1000");
  EXPECT_EQ(frf::find_meta(h.metadata, "averages"), "1");
  // The whole band below Nyquist, DC and Nyquist left out.
  EXPECT_EQ(frf::dft_frf(u, y, 1000.0, 0.0, 500.0).freq_hz.size(), 499U);
}

TEST(WelchMetadataTest, EstimateWritesTheFormatsMetadataInOrder) {
  const std::vector<double> u = white(5000, 61);
  frf::WelchSpectra w(1000.0, {.segment_samples = 1024, .overlap = 0.25}, u.size());
  w.add_record(u, fir({1.0, 0.5}, u));
  const frf::Frf h = frf::estimate_frf(w, frf::Estimator::hv);
  const frf::Metadata expected = {{"estimator", "hv"},         {"window", "hann"},
                                  {"segment_samples", "1024"}, {"overlap", "0.25"},
                                  {"averages", "6"},           {"sample_rate_hz", "1000"}};
  EXPECT_EQ(h.metadata, expected);  // (5000 − 1024) / 768 + 1 = 6
  EXPECT_EQ(h.freq_hz.size(), 511U);
}

// ---------------------------------------------------------------------------------------------
// Bad input

namespace {
std::string message_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const frf::InputError& e) {
    return e.what();
  }
  return "(no InputError)";
}
}  // namespace

TEST(WelchErrorsTest, OptionsNameTheFlagAndTheRule) {
  EXPECT_EQ(message_of([] { frf::WelchOptions{.segment_samples = 8192}.validate(5000); }),
            "--segment-samples: 8192 is longer than the record (5000 samples)");
  EXPECT_EQ(message_of([] { frf::WelchOptions{.segment_samples = 2}.validate(5000); }),
            "--segment-samples: 2 is too short (at least 4)");
  EXPECT_EQ(message_of([] { frf::WelchOptions{.overlap = 1.0}.validate(5000); }),
            "--overlap: 1 is outside [0, 1)");
  EXPECT_EQ(message_of([] { frf::WelchOptions{.overlap = -0.1}.validate(5000); }),
            "--overlap: -0.1 is outside [0, 1)");
  EXPECT_EQ(message_of([] { frf::WelchOptions{.overlap = std::nan("")}.validate(5000); }),
            "--overlap: nan is outside [0, 1)");
  EXPECT_EQ(message_of([] { frf::WelchOptions{}.validate(10); }),
            "record: 10 samples is too short for the default segment (at least 16 samples)");
  EXPECT_EQ(message_of([] { frf::WelchSpectra(0.0, {}, 5000); }),
            "--fs: must be positive and finite (got 0)");
  EXPECT_EQ(message_of([] { frf::WelchSpectra(1000.0, {.segment_samples = 8192}, 5000); }),
            "--segment-samples: 8192 is longer than the record (5000 samples)");
}

TEST(WelchErrorsTest, BadRecordsAreRejectedWithOneLineAndLeaveTheSpectraUnchanged) {
  frf::WelchSpectra w(1000.0, {.segment_samples = 4096}, 5000);
  const std::vector<double> u = white(5000, 71);
  const std::vector<double> y = fir({1.0, 0.5}, u);
  w.add_record(u, y);
  const std::vector<double> suu = w.Suu();
  const std::vector<double> short_u = white(3000, 72);
  EXPECT_EQ(message_of([&] { w.add_record(short_u, short_u); }),
            "record: 3000 samples is shorter than one segment (4096)");
  EXPECT_EQ(message_of([&] { w.add_record(u, std::span<const double>(y).first(4999)); }),
            "output: has 4999 samples, the input 5000");
  EXPECT_EQ(message_of([&] { w.add_record(u, y, short_u); }),
            "ref: has 3000 samples, the input 5000");
  EXPECT_EQ(message_of([&] { w.add_record(u, y, u); }),
            "ref: given for some records and not for others");
  EXPECT_EQ(message_of([&] { w.add_record(std::vector<double>(5000, 0.0), y); }),
            "input: is zero (no excitation)");
  EXPECT_EQ(message_of([&] { w.add_record(std::vector<double>(5000, 2.5), y); }),
            "input: is constant at 2.5 (no excitation)");
  std::vector<double> bad = y;
  bad[7] = std::nan("");
  EXPECT_EQ(message_of([&] { w.add_record(u, bad); }), "output: sample 7 (counting from 0) is nan");
  bad = u;
  bad[4321] = -HUGE_VAL;
  EXPECT_EQ(message_of([&] { w.add_record(bad, y); }),
            "input: sample 4321 (counting from 0) is -inf");
  EXPECT_EQ(w.averages(), 1U);
  EXPECT_EQ(w.Suu(), suu);
  EXPECT_EQ(message_of([&] { (void)frf::estimate_frf(w, frf::Estimator::closed_loop); }),
            "ref: the closed_loop estimator needs the reference column (none was given)");
}

TEST(WelchErrorsTest, ARampHasNoExcitationLeftAfterLinearDetrending) {
  std::vector<double> ramp(2048);
  for (std::size_t k = 0; k < ramp.size(); ++k) ramp[k] = 3.0 + 0.25 * static_cast<double>(k);
  const std::vector<double> y = white(2048, 81);
  frf::WelchSpectra lin(1000.0, {.segment_samples = 256, .detrend = frf::Detrend::linear}, 2048);
  EXPECT_EQ(message_of([&] { lin.add_record(ramp, y); }),
            "input: has nothing left after linear detrending (no excitation)");
  EXPECT_EQ(lin.averages(), 0U);
  // The same ramp is (leaky) excitation once only its mean is removed.
  frf::WelchSpectra mean(1000.0, {.segment_samples = 256}, 2048);
  EXPECT_NO_THROW(mean.add_record(ramp, y));
  EXPECT_THROW((void)frf::estimate_frf(lin, frf::Estimator::h1), std::logic_error);
}

TEST(WelchErrorsTest, DftRatioRejectsABandWithoutLines) {
  const std::vector<double> u = white(1000, 91);
  EXPECT_EQ(message_of([&] { (void)frf::dft_frf(u, u, 1000.0, 0.1, 0.2); }),
            "band: no DFT line within [0.1, 0.2] Hz (line spacing 1 Hz)");
  EXPECT_EQ(message_of([&] { (void)frf::dft_frf(u, u, 1000.0, 5.0, 2.0); }),
            "band: [5, 2] Hz is not a band with 0 <= f0 < f1");
  EXPECT_EQ(
      message_of([&] { (void)frf::dft_frf(std::vector<double>(1000, 1.0), u, 1000.0, 1, 2); }),
      "input: is constant at 1 (no excitation)");
}

// ---------------------------------------------------------------------------------------------
// Threads

// Estimators on two threads at once (each planning transforms of its own sizes, as parallel
// identify runs do) give bit for bit what they give alone: planning is serialised inside the
// library, execution is thread safe.
TEST(WelchThreadsTest, ConcurrentWelchAndLpmEqualTheirSerialResults) {
  const std::vector<double> u = white(30000, 41);
  std::vector<double> y(u.size());
  for (std::size_t k = 1; k < u.size(); ++k) y[k] = 0.9 * y[k - 1] + 0.5 * u[k - 1];
  auto run = [&](std::size_t variant) {
    std::vector<std::complex<double>> out;
    for (std::size_t i = 0; i < 6; ++i) {
      const std::size_t nperseg = 256U << ((i + variant) % 4);
      frf::WelchSpectra w(1000.0, {.segment_samples = nperseg}, u.size());
      w.add_record(u, y);
      const frf::Frf h = frf::estimate_frf(w, frf::Estimator::h1);
      out.insert(out.end(), h.G.begin(), h.G.end());
      const std::size_t n = u.size() - 1000 * (i + variant);
      const frf::Frf g = frf::lpm(std::span(u).first(n), std::span(y).first(n), 1000.0, {});
      out.insert(out.end(), g.G.begin(), g.G.end());
    }
    return out;
  };
  const std::vector<std::complex<double>> a_alone = run(0);
  const std::vector<std::complex<double>> b_alone = run(1);
  std::vector<std::complex<double>> a;
  std::vector<std::complex<double>> b;
  std::thread ta([&] { a = run(0); });
  std::thread tb([&] { b = run(1); });
  ta.join();
  tb.join();
  EXPECT_EQ(a, a_alone);
  EXPECT_EQ(b, b_alone);
}
