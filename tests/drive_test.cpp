// SPDX-License-Identifier: GPL-3.0-or-later
// The voltage-commanded motor (docs/MATH.md §6.4): its current recursion against the ODE's closed
// form, and a run's u → acc_m and i_m → acc_m responses against the exact electromechanical FRF.
#include "frf/drive.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <complex>
#include <cstdio>
#include <numbers>
#include <vector>

#include <gtest/gtest.h>

#include "frf/chain.hpp"
#include "frf/error.hpp"
#include "frf/lti_plant.hpp"
#include "frf/runner.hpp"
#include "frf/state_space.hpp"

namespace {

constexpr double kPi = std::numbers::pi;
constexpr frf::VoltageDrive kDrive{
    .resistance_ohm = 1.0, .inductance_h = 2e-3, .motor_constant = 0.3};

TEST(VoltageDriveModel, StepVoltageAtRestGivesTheExponentialCurrent) {
  // ω ≡ 0: i(t) = (u/R)(1 − e^{−tR/L}) at every sample.
  frf::VoltageDriveModel drive(kDrive, 1000.0);
  EXPECT_EQ(drive.current(), 0.0);
  for (int k = 1; k <= 50; ++k) {
    drive.advance(12.0, 0.0);
    const double t = k * 1e-3;
    EXPECT_NEAR(drive.current(), 12.0 * (1.0 - std::exp(-t / 2e-3)), 1e-13) << k;
  }
  EXPECT_DOUBLE_EQ(drive.torque(), 0.3 * drive.current());
}

TEST(VoltageDriveModel, LinearSpeedIsIntegratedExactlyAfterTheFirstSample) {
  // ω = α t; the first sample has no previous speed, so it takes ω ≡ 0 there; from t_1 on the
  // extrapolated speed is the true one and i follows the ODE's closed form
  // i(t) = i_p(t) + (i_1 − i_p(t_1)) e^{−(t − t_1)R/L}, i_p(t) = (u − Kα t)/R + K α L/R².
  const double R = 1.0, L = 2e-3, K = 0.3, u = 5.0, alpha = 40.0, T = 1e-3;
  frf::VoltageDriveModel drive(kDrive, 1000.0);
  drive.advance(u, 0.0);
  const double i1 = drive.current();
  EXPECT_NEAR(i1, u / R * (1.0 - std::exp(-T * R / L)), 1e-14);
  const auto i_p = [&](double t) { return (u - K * alpha * t) / R + K * alpha * L / (R * R); };
  for (int k = 1; k < 200; ++k) {
    drive.advance(u, alpha * k * T);
    const double t = (k + 1) * T;
    EXPECT_NEAR(drive.current(), i_p(t) + (i1 - i_p(T)) * std::exp(-(t - T) * R / L), 1e-12) << k;
  }
}

TEST(VoltageDrive, ValuesThatAreNotPositiveNameTheFlag) {
  frf::VoltageDrive d = kDrive;
  d.resistance_ohm = -1.0;
  try {
    d.validate();
    FAIL() << "no error";
  } catch (const frf::InputError& e) {
    EXPECT_STREQ(e.what(), "--voltage-drive: R must be positive, got -1");
  }
  d = kDrive;
  d.inductance_h = 0.0;
  EXPECT_THROW(d.validate(), frf::InputError);
  d = kDrive;
  d.motor_constant = std::nan("");
  EXPECT_THROW(d.validate(), frf::InputError);
}

// ------------------------------------------------------------------- the run's responses

/// The thesis's two-mass chain (docs/MATH.md §2) in LtiPlant's rows pos_m, vel_m, acc_m, pos_l.
frf::StateSpace two_mass() {
  return frf::decoupled_state_space(
      frf::two_mass_chain({.J_m = 6e-3, .J_g = 30e-3, .k_g = 5.0, .d_g = 30e-3}));
}

/// The chain with the winding as one more state (docs/MATH.md §6.4), input u: ẋ = A x + B K i,
/// L di/dt = u − R i − K C_vel x; rows pos_m, vel_m, acc_m, pos_l and i.
frf::StateSpace electromechanical(const frf::StateSpace& g, const frf::VoltageDrive& v) {
  const Eigen::Index n = g.states();
  const double R = v.resistance_ohm, L = v.inductance_h, K = v.motor_constant;
  frf::StateSpace s;
  s.A = Eigen::MatrixXd::Zero(n + 1, n + 1);
  s.A.topLeftCorner(n, n) = g.A;
  s.A.topRightCorner(n, 1) = K * g.B;
  s.A.bottomLeftCorner(1, n) = -(K / L) * g.C.row(1);
  s.A(n, n) = -R / L;
  s.B = Eigen::VectorXd::Zero(n + 1);
  s.B(n) = 1.0 / L;
  s.C = Eigen::MatrixXd::Zero(g.outputs() + 1, n + 1);
  s.C.topLeftCorner(g.outputs(), n) = g.C;
  s.C.topRightCorner(g.outputs(), 1) = K * g.D;
  s.C(g.outputs(), n) = 1.0;
  s.D = Eigen::VectorXd::Zero(g.outputs() + 1);
  return s;
}

/// Lines of a multisine of period N = 4 fs samples (0.25 Hz apart): 0.5, 2, 5 (the resonance),
/// 10, 20 and 50 Hz.
constexpr std::array<int, 6> kLines = {2, 8, 20, 40, 80, 200};

std::complex<double> dft_line(const std::vector<double>& x, std::size_t from, std::size_t n,
                              int line) {
  std::complex<double> sum = 0.0;
  for (std::size_t k = 0; k < n; ++k) {
    sum += x[from + k] *
           std::polar(1.0, -2.0 * kPi * line * static_cast<double>(k) / static_cast<double>(n));
  }
  return sum;
}

struct Responses {
  std::vector<std::complex<double>> acc_per_u, acc_per_i;
};

/// Runs 8 periods of the multisine voltage through the drive and the foh'd chain at fs and
/// takes the last period's DFT ratios, the steady state (transients decay as e^{−2.5 t} or
/// faster, so by 7 periods to e^{−70}).
Responses measured(double fs) {
  frf::LtiPlant plant(two_mass(), frf::kChainOutputs,
                      {.sample_rate_hz = fs, .hold = frf::Hold::foh});
  const auto n = static_cast<std::size_t>(4.0 * fs);
  std::vector<double> u(8 * n, 0.0);
  for (std::size_t k = 0; k < u.size(); ++k) {
    for (std::size_t j = 0; j < kLines.size(); ++j) {
      u[k] += std::cos(2.0 * kPi * kLines[j] * static_cast<double>(k % n) / static_cast<double>(n) +
                       0.7 * static_cast<double>(j * j));
    }
  }
  frf::RunOptions o;
  o.voltage_drive = kDrive;
  const frf::RunResult r = frf::run_experiment(plant, u, o);
  EXPECT_EQ(r.log.names,
            (std::vector<std::string>{"t", "u", "i_m", "acc_m", "pos_m", "vel_m", "pos_l"}));
  EXPECT_EQ(r.log.meta("drive"), "voltage R=1 L=0.002 K=0.3");
  Responses out;
  for (const int line : kLines) {
    const std::complex<double> U = dft_line(r.log.column("u"), 7 * n, n, line);
    const std::complex<double> I = dft_line(r.log.column("i_m"), 7 * n, n, line);
    const std::complex<double> A = dft_line(r.log.column("acc_m"), 7 * n, n, line);
    out.acc_per_u.push_back(A / U);
    out.acc_per_i.push_back(A / I);
  }
  return out;
}

std::vector<double> line_omegas() {
  std::vector<double> w;
  for (const int line : kLines) w.push_back(2.0 * kPi * 0.25 * line);
  return w;
}

/// |a − b| / |b| per line, `scale` b being the reference.
std::vector<double> errors(const std::vector<std::complex<double>>& a, const Eigen::MatrixXcd& b,
                           int row, double scale = 1.0) {
  std::vector<double> e;
  for (std::size_t j = 0; j < a.size(); ++j) {
    const std::complex<double> ref = scale * b(row, static_cast<Eigen::Index>(j));
    e.push_back(std::abs(a[j] - ref) / std::abs(ref));
  }
  return e;
}

double worst(const std::vector<double>& e) { return *std::max_element(e.begin(), e.end()); }

TEST(VoltageDriveRun, TheElectromechanicalStateSpaceIsTheClosedForm) {
  // acc/u = K G(s) / (L s + R + K² G(s)/s), G = acc_m/τ_m of the chain.
  const std::vector<double> w = line_omegas();
  const Eigen::MatrixXcd g = frf::frequency_response(two_mass(), w);
  const Eigen::MatrixXcd h = frf::frequency_response(electromechanical(two_mass(), kDrive), w);
  for (std::size_t j = 0; j < w.size(); ++j) {
    const auto J = static_cast<Eigen::Index>(j);
    const std::complex<double> s(0.0, w[j]);
    const double K = kDrive.motor_constant;
    const std::complex<double> closed =
        K * g(2, J) / (kDrive.inductance_h * s + kDrive.resistance_ohm + K * K * g(2, J) / s);
    EXPECT_NEAR(std::abs(h(2, J) / closed - 1.0), 0.0, 1e-12) << w[j];
  }
}

TEST(VoltageDriveRun, VoltageToAccelerationIsTheSampledElectromechanicalResponse) {
  // The exact reference: the electromechanical system sampled with the voltage held (zoh).
  // Measured relative errors at 1 kHz on 0.5, 2, 5, 10, 20, 50 Hz: 9.3e-4, 3.0e-2 (2 Hz lies on
  // the anti-resonance of acc_m/τ_m, 2.05 Hz, where |G| is small), 1.5e-3, 7.7e-4, 1.1e-3,
  // 2.1e-3; at 2 kHz each a quarter of that (second order in T). Against the continuous closed
  // form the voltage's hold itself differs by 1.7e-3 … 0.17 (its half-sample delay).
  constexpr std::array<double, kLines.size()> kTolerance1k = {2e-3, 4e-2, 3e-3, 2e-3, 2e-3, 4e-3};
  const std::vector<double> w = line_omegas();
  const frf::StateSpace em = electromechanical(two_mass(), kDrive);
  std::vector<double> at_1k;
  for (const double fs : {1000.0, 2000.0}) {
    const Responses r = measured(fs);
    const Eigen::MatrixXcd exact =
        frf::frequency_response(frf::discretise(em, 1.0 / fs, frf::Hold::zoh), w);
    const std::vector<double> e = errors(r.acc_per_u, exact, 2);
    const double hold = worst(errors(r.acc_per_u, frf::frequency_response(em, w), 2));
    std::printf("fs %g Hz: u -> acc_m worst scheme error %.3g, vs continuous %.3g\n", fs, worst(e),
                hold);
    for (std::size_t j = 0; j < e.size(); ++j) {
      if (fs == 1000.0) {
        EXPECT_LT(e[j], kTolerance1k[j]) << "line " << kLines[j];
      } else {
        EXPECT_LT(e[j], at_1k[j] / 3.5) << "not second order at line " << kLines[j];
      }
    }
    at_1k = e;
  }
}

TEST(VoltageDriveRun, CurrentToAccelerationIsKTimesTheChainsFohResponse) {
  // The plant takes K i_k with a first-order hold: i_m → acc_m is K G_foh to rounding, and G_foh
  // is within 1e-3 of the continuous G on these lines at 1 kHz (docs/MATH.md §6).
  const std::vector<double> w = line_omegas();
  const Responses r = measured(1000.0);
  const Eigen::MatrixXcd foh =
      frf::frequency_response(frf::discretise(two_mass(), 1e-3, frf::Hold::foh), w);
  const double e = worst(errors(r.acc_per_i, foh, 2, kDrive.motor_constant));
  const double continuous =
      worst(errors(r.acc_per_i, frf::frequency_response(two_mass(), w), 2, kDrive.motor_constant));
  std::printf("i_m -> acc_m: vs K G_foh %.3g, vs K G %.3g\n", e, continuous);
  EXPECT_LT(e, 1e-9);
  EXPECT_LT(continuous, 1e-3);
}

TEST(VoltageDriveRun, IsOpenLoopOnly) {
  frf::LtiPlant plant(two_mass(), frf::kChainOutputs, {.hold = frf::Hold::foh});
  frf::RunOptions o;
  o.voltage_drive = kDrive;
  o.closed_loop = true;
  o.servo_kp = 1.0;
  try {
    frf::run_experiment(plant, std::vector<double>(10, 1.0), o);
    FAIL() << "no error";
  } catch (const frf::InputError& e) {
    EXPECT_STREQ(e.what(),
                 "--voltage-drive: is open loop only (the servo commands torque), drop "
                 "--closed-loop");
  }
}

}  // namespace
