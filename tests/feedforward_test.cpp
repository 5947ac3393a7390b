// SPDX-License-Identifier: GPL-3.0-or-later
// The inverse-dynamics feed-forward (docs/MATH.md §9, §11, §12): alone, open loop, on the plant it
// inverts it tracks the move (continuous torque: RK4 on the physical chain; held torque: the
// exact zoh discretisation) to the figures docs/MATH.md §9 gives; its signals satisfy the model's
// own equations; sample() agrees with evaluate(); bad options are named.
#include "match/feedforward.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "frf/chain.hpp"
#include "frf/error.hpp"
#include "frf/state_space.hpp"

namespace {

constexpr Eigen::Index kPosL = 3;  // row of frf::kChainOutputs

// docs/MATH.md §14, Fig 2.10 and Fig 2.7.
const match::ThreeMassParams kFig210{
    .J_m = 6e-3, .J_g = 30e-3, .J_l = 60e-3, .k_g = 5.0, .k_l = 5.0, .d_g = 30e-3, .d_l = 30e-3};
const match::TwoMassParams kFig27{.J_m = 6e-3, .J_g = 30e-3, .k_g = 5.0, .d_g = 30e-3};

// max |φ_l(t) − q(t)| of the physical chain driven open loop by the continuous feed-forward
// torque, classical RK4 with step h over 6 s (torque from sample() on the half-step grid).
double continuous_tracking_error(const frf::StateSpace& sys, const match::ffw::Trajectory& traj,
                                 const match::ffw::Feedforward& ff, double h) {
  const auto steps = static_cast<std::size_t>(std::lround(6.0 / h));
  std::vector<match::ffw::MotorReference> u(2 * steps + 1);
  ff.sample(0.0, 0.5 * h, u);
  Eigen::VectorXd x = Eigen::VectorXd::Zero(sys.states());
  auto f = [&](const Eigen::VectorXd& s, double tau) -> Eigen::VectorXd {
    return sys.A * s + sys.B * tau;
  };
  double worst = 0.0;
  for (std::size_t k = 0; k < steps; ++k) {
    const double u0 = u[2 * k].torque, u1 = u[2 * k + 1].torque, u2 = u[2 * k + 2].torque;
    const Eigen::VectorXd k1 = f(x, u0);
    const Eigen::VectorXd k2 = f(x + 0.5 * h * k1, u1);
    const Eigen::VectorXd k3 = f(x + 0.5 * h * k2, u1);
    const Eigen::VectorXd k4 = f(x + h * k3, u2);
    x += h / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
    const double t = static_cast<double>(k + 1) * h;
    worst = std::max(worst, std::abs(sys.C.row(kPosL).dot(x) - traj.derivative(t, 0)));
  }
  return worst;
}

// max |φ_l(t_k) − q(t_k)| with the torque held over [t_k, t_k + T) and taken at t_k + offset.
double held_tracking_error(const frf::StateSpace& sys, const match::ffw::Trajectory& traj,
                           const match::ffw::Feedforward& ff, double T, double offset) {
  const frf::DiscreteStateSpace d = frf::discretise(sys, T, frf::Hold::zoh);
  const auto steps = static_cast<std::size_t>(std::lround(6.0 / T));
  std::vector<match::ffw::MotorReference> u(steps);
  ff.sample(offset, T, u);
  Eigen::VectorXd x = Eigen::VectorXd::Zero(sys.states());
  double worst = 0.0;
  for (std::size_t k = 0; k < steps; ++k) {
    x = d.Phi * x + d.Gamma0 * u[k].torque;
    const double t = static_cast<double>(k + 1) * T;
    worst = std::max(worst, std::abs(d.C.row(kPosL).dot(x) - traj.derivative(t, 0)));
  }
  return worst;
}

TEST(Feedforward, ExactThreeMassInverseAloneTracksTheMoveTo1e8InContinuousTime) {
  const match::ffw::Trajectory traj({});
  const match::ffw::Feedforward ff(traj, kFig210, {});
  EXPECT_EQ(ff.states(), 2);
  const frf::StateSpace sys = frf::physical_state_space(kFig210.chain());
  // docs/MATH.md §9: about 4e-9 rad; RK4 at 0.2 ms contributes far less.
  EXPECT_LE(continuous_tracking_error(sys, traj, ff, 2e-4), 1e-8);
}

TEST(Feedforward, HeldTorqueAtMidIntervalTracksTo1e6AndAtTheSampleInstantFarWorse) {
  const match::ffw::Trajectory traj({});
  const match::ffw::Feedforward ff(traj, kFig210, {});
  const frf::StateSpace sys = frf::physical_state_space(kFig210.chain());
  const double T = 1e-3;
  // docs/MATH.md §9: 2e-7 rad at mid-interval, 5e-4 rad at t_k (half a sample late).
  const double mid = held_tracking_error(sys, traj, ff, T, 0.5 * T);
  const double instant = held_tracking_error(sys, traj, ff, T, 0.0);
  EXPECT_LE(mid, 1e-6);
  EXPECT_GT(instant, 2.5e-4);
  EXPECT_LT(instant, 1e-3);
  EXPECT_GT(instant, 100.0 * mid);
}

TEST(Feedforward, ExactTwoMassInverseAloneTracksTheMoveInContinuousTime) {
  const match::ffw::Trajectory traj({});
  const match::ffw::Feedforward ff(traj, kFig27, {});
  EXPECT_EQ(ff.states(), 1);
  const frf::StateSpace sys = frf::physical_state_space(kFig27.chain());
  EXPECT_LE(continuous_tracking_error(sys, traj, ff, 2e-4), 1e-8);
}

// The model's own equations (docs/MATH.md §2): J_g φ̈_l = d_g(φ̇_m − φ̇_l) + k_g(φ_m − φ_l) and
// τ = J_m φ̈_m + J_g φ̈_l, with φ̇_m, φ̈_m against central differences of φ_m, φ̇_m.
TEST(Feedforward, TwoMassSignalsSatisfyTheModelEquationsAndAreDerivativesOfEachOther) {
  const match::ffw::Trajectory traj({});
  const match::ffw::Feedforward ff(traj, kFig27, {});
  const auto& p = kFig27;
  const double h = 1e-5;
  for (int i = 0; i < 60; ++i) {
    const double t = 0.0371 + 0.1 * i;
    const match::ffw::MotorReference r = ff.evaluate(t);
    std::array<double, 5> q{};
    traj.evaluate(t, q);
    EXPECT_NEAR(p.J_g * q[2], p.d_g * (r.velocity - q[1]) + p.k_g * (r.position - q[0]), 1e-12);
    EXPECT_NEAR(r.torque, p.J_m * r.acceleration + p.J_g * q[2], 1e-12);
    EXPECT_NEAR(r.compliance, q[0] - r.position, 1e-15);
    EXPECT_NEAR(r.compliance_rate, q[1] - r.velocity, 1e-12);
    const match::ffw::MotorReference a = ff.evaluate(t - h), b = ff.evaluate(t + h);
    EXPECT_NEAR((b.position - a.position) / (2 * h), r.velocity, 1e-6) << t;
    EXPECT_NEAR((b.velocity - a.velocity) / (2 * h), r.acceleration, 1e-4) << t;
  }
}

TEST(Feedforward, UndampedGearboxIsTheStaticGainOfMath9) {
  const match::ffw::Trajectory traj({});
  const match::TwoMassParams p{.J_m = 6e-3, .J_g = 30e-3, .k_g = 5.0, .d_g = 0.0};
  const match::ffw::Feedforward ff(traj, p, {});
  EXPECT_EQ(ff.states(), 0);
  for (const double t : {0.1, 0.55, 1.2}) {
    std::array<double, 7> q{};
    traj.evaluate(t, q);
    const match::ffw::MotorReference r = ff.evaluate(t);
    const double G = p.J_g / p.k_g;
    EXPECT_NEAR(r.position, q[0] + G * q[2], 1e-14);
    EXPECT_NEAR(r.velocity, q[1] + G * q[3], 1e-13);
    EXPECT_NEAR(r.acceleration, q[2] + G * q[4], 1e-12);
  }
}

TEST(Feedforward, SampleAgreesWithEvaluateAcrossBreakpointsAndAfterTheMove) {
  const match::ffw::Trajectory traj({});
  for (const match::ffw::FeedforwardKind kind :
       {match::ffw::FeedforwardKind::exact, match::ffw::FeedforwardKind::thesis}) {
    const match::ffw::Feedforward ff(traj, kFig210, {.kind = kind});
    // Rounding: the exact cascade has 2 states; the thesis's has 10 with poles at 400 rad/s,
    // whose particular solution W carries powers of 1/400 against e^{Aτ} of the stiff part.
    const double tol = kind == match::ffw::FeedforwardKind::exact ? 1e-13 : 1e-9;
    std::vector<match::ffw::MotorReference> s(3000);
    ff.sample(-0.0105, 0.001, s);
    for (std::size_t k = 0; k < s.size(); k += 7) {
      const match::ffw::MotorReference e = ff.evaluate(-0.0105 + 0.001 * static_cast<double>(k));
      EXPECT_NEAR(s[k].position, e.position, tol) << k;
      EXPECT_NEAR(s[k].torque, e.torque, 100 * tol) << k;
    }
  }
}

TEST(Feedforward, EndsAtRestAtTheTargetAndNoneIsTheLinkReference) {
  const match::ffw::Trajectory traj({.q0 = 0.2, .q1 = 1.2});
  const match::ffw::Feedforward ff(traj, kFig210, {});
  const match::ffw::MotorReference end = ff.evaluate(6.0);
  EXPECT_NEAR(end.position, 1.2, 1e-12);
  EXPECT_NEAR(end.velocity, 0.0, 1e-12);
  EXPECT_NEAR(end.torque, 0.0, 1e-12);
  EXPECT_EQ(ff.evaluate(-1.0).position, 0.2);

  const match::ffw::Feedforward none(traj, kFig210, {.kind = match::ffw::FeedforwardKind::none});
  std::array<double, 3> q{};
  traj.evaluate(0.6, q);
  const match::ffw::MotorReference r = none.evaluate(0.6);
  EXPECT_DOUBLE_EQ(r.position, q[0]);
  EXPECT_DOUBLE_EQ(r.velocity, q[1]);
  EXPECT_EQ(r.torque, 0.0);
}

// The thesis variant delays φ̇_m and φ̈_m by the smoother (≈ 2/ω_c² each): as ω_c grows it
// approaches the exact inverse.
TEST(Feedforward, ThesisVariantApproachesTheExactInverseAsTheSmootherWidens) {
  const match::ffw::Trajectory traj({});
  const match::ffw::Feedforward exact(traj, kFig27, {});
  const match::ffw::Feedforward slow(traj, kFig27, {.kind = match::ffw::FeedforwardKind::thesis});
  const match::ffw::Feedforward fast(
      traj, kFig27, {.kind = match::ffw::FeedforwardKind::thesis, .omega_c = 100.0});
  EXPECT_EQ(slow.states(), 5);
  double slow_err = 0.0, fast_err = 0.0;
  for (int i = 0; i < 300; ++i) {
    const double t = 0.005 * i;
    const double e = exact.evaluate(t).torque;
    slow_err = std::max(slow_err, std::abs(slow.evaluate(t).torque - e));
    fast_err = std::max(fast_err, std::abs(fast.evaluate(t).torque - e));
  }
  EXPECT_GT(slow_err, 1e-3);
  EXPECT_LT(fast_err, slow_err / 10.0);  // delay 2/ω_c² falls 25×
}

TEST(Feedforward, BadOptionsAndTooRoughTrajectoriesAreNamed) {
  const match::ffw::Trajectory traj({});
  try {
    const match::ffw::Feedforward ff(traj, kFig27,
                                     {.kind = match::ffw::FeedforwardKind::thesis, .omega_c = 0.0});
    FAIL();
  } catch (const frf::InputError& e) {
    EXPECT_EQ(std::string(e.what()), "omega_c: must be positive and finite, got 0");
  }
  match::TwoMassParams bad = kFig27;
  bad.J_m = -1e-3;
  EXPECT_THROW(match::ffw::Feedforward(traj, bad, {}), frf::InputError);
  try {
    const match::ffw::Feedforward ff(
        traj, kFig27,
        {.kind = match::ffw::FeedforwardKind::none, .compensation = {.angle_slope = 1}});
    FAIL();
  } catch (const frf::InputError& e) {
    EXPECT_EQ(e.field(), "compensation");
  }
  // The undamped three-mass inverse needs φ_l⁽⁶⁾; one extra window gives only φ_l⁽⁵⁾.
  const match::ffw::Trajectory rough({.extra_smoothing = 1});
  match::ThreeMassParams undamped = kFig210;
  undamped.d_g = undamped.d_l = 0.0;
  try {
    const match::ffw::Feedforward ff(rough, undamped, {});
    FAIL();
  } catch (const frf::InputError& e) {
    EXPECT_EQ(e.field(), "extra_smoothing");
    EXPECT_NE(std::string(e.what()).find("order 6"), std::string::npos) << e.what();
  }
  EXPECT_NO_THROW(
      match::ffw::Feedforward(match::ffw::Trajectory({.extra_smoothing = 2}), undamped, {}));
}

}  // namespace
