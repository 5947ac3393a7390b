// SPDX-License-Identifier: GPL-3.0-or-later
// Chirp runners: open and closed loop, sensor models, the log they write (docs/FORMATS.md §1).
#include "frf/runner.hpp"

#include <cmath>
#include <numbers>

#include <gtest/gtest.h>

#include "frf/chain.hpp"
#include "frf/error.hpp"
#include "frf/excitation.hpp"
#include "frf/lti_plant.hpp"
#include "frf/sensor.hpp"

namespace {

frf::LtiPlant thesis_two_mass() {
  return {frf::decoupled_state_space(
              frf::two_mass_chain({.J_m = 6e-3, .J_g = 30e-3, .k_g = 5.0, .d_g = 30e-3})),
          frf::kChainOutputs, frf::LtiPlant::Options{}};
}

std::vector<double> short_chirp() {
  frf::ChirpOptions o;
  o.duration_s = 5.0;
  o.fade_s = 0.5;
  return frf::chirp(o, 1000.0);
}

TEST(Runner, OpenLoopLogsTheTorqueAndThePlantOutputsInFormatOrder) {
  frf::LtiPlant plant = thesis_two_mass();
  const std::vector<double> tau = short_chirp();
  const frf::RunResult r = frf::run_experiment(plant, tau, {});
  ASSERT_EQ(r.status, frf::RunResult::Status::ok);
  EXPECT_EQ(r.log.names,
            (std::vector<std::string>{"t", "tau_m", "acc_m", "pos_m", "vel_m", "pos_l"}));
  EXPECT_EQ(r.log.column("tau_m"), tau);
  EXPECT_EQ(r.log.meta("sample_rate_hz"), "1000");
  EXPECT_EQ(r.log.column("t")[1234], 1.234);
  // The same plant stepped directly, sample by sample, gives the same acceleration.
  frf::LtiPlant again = thesis_two_mass();
  std::vector<double> acc(tau.size());
  for (std::size_t k = 0; k < tau.size(); ++k) {
    again.step(std::span<const double>(tau).subspan(k, 1),
               {.acc_m = std::span<double>(acc).subspan(k, 1)});
  }
  EXPECT_EQ(r.log.column("acc_m"), acc);
}

TEST(Runner, NoiseHasTheRequestedSnrOnEveryChannel) {
  frf::LtiPlant plant = thesis_two_mass();
  const std::vector<double> tau = short_chirp();
  const frf::RunResult clean = frf::run_experiment(plant, tau, {});
  frf::RunOptions o;
  o.output_snr_db = 40.0;
  o.input_snr_db = 30.0;
  o.seed = 3;
  const frf::RunResult noisy = frf::run_experiment(plant, tau, o);
  for (const std::string c : {"tau_m", "acc_m", "pos_m", "vel_m", "pos_l"}) {
    const auto& x = clean.log.column(c);
    const auto& y = noisy.log.column(c);
    std::vector<double> n(x.size());
    for (std::size_t k = 0; k < x.size(); ++k) n[k] = y[k] - x[k];
    const double snr = 20.0 * std::log10(frf::rms(x) / frf::rms(n));
    EXPECT_NEAR(snr, c == "tau_m" ? 30.0 : 40.0, 1e-9) << c;
  }
  // Each channel has its own noise.
  EXPECT_NE(noisy.log.column("pos_m")[100] - clean.log.column("pos_m")[100],
            noisy.log.column("pos_l")[100] - clean.log.column("pos_l")[100]);
}

TEST(Runner, EncoderQuantisesTheMotorAngleToWholeCounts) {
  frf::LtiPlant plant = thesis_two_mass();
  frf::RunOptions o;
  o.encoder_counts = 4096;
  const frf::RunResult r = frf::run_experiment(plant, short_chirp(), o);
  const double step = 2.0 * std::numbers::pi / 4096.0;
  for (const double p : r.log.column("pos_m")) {
    EXPECT_NEAR(p / step, std::round(p / step), 1e-6);
  }
  // Velocity is the central difference of the quantised angle.
  const auto& p = r.log.column("pos_m");
  const auto& v = r.log.column("vel_m");
  EXPECT_NEAR(v[2000], (p[2001] - p[1999]) * 500.0, 1e-9);
}

TEST(Runner, ClosedLoopServoActsOnThePreviousSampleAndLogsTheReference) {
  frf::LtiPlant plant = thesis_two_mass();
  frf::RunOptions o;
  o.closed_loop = true;
  o.inject = frf::Injection::reference;
  o.servo_kp = 1.4;
  o.servo_kd = 0.3;
  std::vector<double> ref = short_chirp();
  for (double& x : ref) x *= 0.02;
  const frf::RunResult r = frf::run_experiment(plant, ref, o);
  ASSERT_EQ(r.status, frf::RunResult::Status::ok);
  EXPECT_EQ(r.log.column("ref"), ref);
  EXPECT_EQ(r.log.meta("injection"), "reference");
  const auto& tau = r.log.column("tau_m");
  const auto& pos = r.log.column("pos_m");
  const auto& vel = r.log.column("vel_m");
  EXPECT_EQ(tau[0], 1.4 * ref[0]);
  for (std::size_t k = 1; k < tau.size(); k += 97) {
    EXPECT_DOUBLE_EQ(tau[k], 1.4 * (ref[k] - pos[k - 1]) - 0.3 * vel[k - 1]) << k;
  }
}

TEST(Runner, ClosedLoopTorqueInjectionAddsTheExcitationToTheServoTorque) {
  frf::LtiPlant plant = thesis_two_mass();
  frf::RunOptions o;
  o.closed_loop = true;
  o.servo_kp = 1.4;
  o.servo_kd = 0.3;
  const std::vector<double> exc = short_chirp();
  const frf::RunResult r = frf::run_experiment(plant, exc, o);
  const auto& tau = r.log.column("tau_m");
  const auto& pos = r.log.column("pos_m");
  const auto& vel = r.log.column("vel_m");
  EXPECT_EQ(r.log.column("ref"), exc);
  for (std::size_t k = 1; k < tau.size(); k += 89) {
    EXPECT_DOUBLE_EQ(tau[k], 1.4 * (0.0 - pos[k - 1]) - 0.3 * vel[k - 1] + exc[k]) << k;
  }
}

TEST(Runner, DivergingClosedLoopIsReportedAsUnstable) {
  // k_p = 1e4 on J_tot = 0.036 with one sample of delay: the loop gain far exceeds the
  // delay margin, and the angle grows without bound.
  frf::LtiPlant plant = thesis_two_mass();
  frf::RunOptions o;
  o.closed_loop = true;
  o.servo_kp = 1e4;
  const frf::RunResult r = frf::run_experiment(plant, short_chirp(), o);
  EXPECT_EQ(r.status, frf::RunResult::Status::unstable);
  EXPECT_EQ(
      r.message.rfind("the closed loop diverged: motor angle or velocity beyond 1e12 at t = ", 0),
      0U)
      << r.message;
  EXPECT_TRUE(r.log.names.empty());
}

TEST(Runner, OptionsThatBreakARuleNameTheirFlag) {
  frf::LtiPlant plant = thesis_two_mass();
  frf::RunOptions o;
  o.closed_loop = true;
  try {
    frf::run_experiment(plant, short_chirp(), o);
    FAIL() << "no error";
  } catch (const frf::InputError& e) {
    EXPECT_STREQ(e.what(), "--servo-kp: must be positive in closed loop, got 0");
  }
  o = {};
  o.encoder_counts = -1;
  EXPECT_THROW(frf::run_experiment(plant, short_chirp(), o), frf::InputError);
}

/// The thesis's two-mass plant that also keeps every torque sample it was given.
class RecordingPlant final : public frf::Plant {
 public:
  std::vector<frf::Signal> outputs() const override { return inner_.outputs(); }
  double sample_rate_hz() const override { return inner_.sample_rate_hz(); }
  void reset() override {
    inner_.reset();
    received.clear();
  }
  void step(std::span<const double> tau, const frf::OutputBlock& out) override {
    received.insert(received.end(), tau.begin(), tau.end());
    inner_.step(tau, out);
  }
  std::vector<double> received;

 private:
  frf::LtiPlant inner_ = thesis_two_mass();
};

TEST(Runner, ProcessNoiseIsATorqueAtThePlantInputThatTheLogDoesNotShow) {
  const std::vector<double> tau = short_chirp();
  frf::LtiPlant plain = thesis_two_mass();
  const frf::RunResult clean = frf::run_experiment(plain, tau, {});
  RecordingPlant plant;
  frf::RunOptions o;
  o.process_snr_db = 20.0;
  o.seed = 5;
  const frf::RunResult noisy = frf::run_experiment(plant, tau, o);
  EXPECT_EQ(noisy.log.column("tau_m"), tau);  // the logged torque is the commanded one
  std::vector<double> w(tau.size());
  for (std::size_t k = 0; k < tau.size(); ++k) w[k] = plant.received[k] - tau[k];
  EXPECT_NEAR(20.0 * std::log10(frf::rms(tau) / frf::rms(w)), 20.0, 1e-9);
  // By linearity the log is the noise-free run plus the plant's response to w alone.
  const frf::RunResult alone = frf::run_experiment(plain, w, {});
  for (const std::string c : {"acc_m", "pos_m", "vel_m", "pos_l"}) {
    const auto& y = noisy.log.column(c);
    const auto& y0 = clean.log.column(c);
    const auto& yw = alone.log.column(c);
    double worst = 0.0;
    for (std::size_t k = 0; k < y.size(); ++k)
      worst = std::max(worst, std::abs(y[k] - y0[k] - yw[k]));
    EXPECT_LT(worst, 1e-9 * frf::rms(y)) << c;
    EXPECT_GT(frf::rms(yw), 1e-3 * frf::rms(y0)) << c;
  }
  // Its own seed: not the output noise's channels.
  o.seed = 6;
  EXPECT_NE(frf::run_experiment(plant, tau, o).log.column("acc_m"), noisy.log.column("acc_m"));
}

TEST(Runner, ClosedLoopServoReactsToTheProcessNoise) {
  frf::RunOptions o;
  o.closed_loop = true;
  o.servo_kp = 1.4;
  o.servo_kd = 0.3;
  const std::vector<double> exc = short_chirp();
  frf::LtiPlant plain = thesis_two_mass();
  const frf::RunResult clean = frf::run_experiment(plain, exc, o);
  RecordingPlant plant;
  o.process_snr_db = 10.0;
  const frf::RunResult noisy = frf::run_experiment(plant, exc, o);
  const auto& tau = noisy.log.column("tau_m");
  const auto& pos = noisy.log.column("pos_m");
  const auto& vel = noisy.log.column("vel_m");
  std::vector<double> w(tau.size()), servo_change(tau.size());
  for (std::size_t k = 0; k < tau.size(); ++k) {
    // The logged torque is still the servo's, from the disturbed measurement.
    if (k > 0) {
      EXPECT_DOUBLE_EQ(tau[k], 1.4 * (0.0 - pos[k - 1]) - 0.3 * vel[k - 1] + exc[k]) << k;
    }
    w[k] = plant.received[k] - tau[k];
    servo_change[k] = tau[k] - clean.log.column("tau_m")[k];
  }
  // 10 dB under the disturbance-free run's torque, and the servo answered it.
  EXPECT_NEAR(20.0 * std::log10(frf::rms(clean.log.column("tau_m")) / frf::rms(w)), 10.0, 1e-9);
  EXPECT_GT(frf::rms(servo_change), 1e-3 * frf::rms(w));
}

TEST(Runner, VelocityFilterActsOnTheLoggedVelocityOnly) {
  frf::LtiPlant plant = thesis_two_mass();
  frf::RunOptions o;
  o.closed_loop = true;
  o.servo_kp = 1.4;
  o.servo_kd = 0.3;
  const std::vector<double> exc = short_chirp();
  const frf::RunResult raw = frf::run_experiment(plant, exc, o);
  o.velocity_filter_hz = 30.0;
  const frf::RunResult filtered = frf::run_experiment(plant, exc, o);
  EXPECT_EQ(filtered.log.column("vel_m"), frf::low_pass(raw.log.column("vel_m"), 30.0, 1000.0));
  for (const std::string c : {"tau_m", "acc_m", "pos_m", "pos_l"}) {
    EXPECT_EQ(filtered.log.column(c), raw.log.column(c)) << c;  // the servo saw the raw speed
  }
  o.velocity_filter_hz = 500.0;
  try {
    frf::run_experiment(plant, exc, o);
    FAIL() << "no error";
  } catch (const frf::InputError& e) {
    EXPECT_STREQ(e.what(), "--velocity-filter-hz: must be below fs/2 = 500 Hz, got 500");
  }
}

TEST(Runner, LinkEncoderQuantisesTheLinkAngleAsEncoderDoes) {
  frf::LtiPlant plant = thesis_two_mass();
  const std::vector<double> tau = short_chirp();
  const frf::RunResult exact = frf::run_experiment(plant, tau, {});
  frf::RunOptions o;
  o.link_encoder_counts = 2048;
  const frf::RunResult r = frf::run_experiment(plant, tau, o);
  EXPECT_EQ(r.log.names, exact.log.names);
  EXPECT_EQ(r.log.column("pos_l"), frf::encoder(exact.log.column("pos_l"), 2048, 1000.0).pos);
  EXPECT_EQ(r.log.column("pos_m"), exact.log.column("pos_m"));
  const double q = 2.0 * std::numbers::pi / 2048.0;
  for (std::size_t k = 0; k < tau.size(); k += 37) {
    EXPECT_LE(std::abs(r.log.column("pos_l")[k] - exact.log.column("pos_l")[k]), q / 2) << k;
  }
  o.link_encoder_counts = -3;
  try {
    frf::run_experiment(plant, tau, o);
    FAIL() << "no error";
  } catch (const frf::InputError& e) {
    EXPECT_STREQ(e.what(), "--link-encoder-counts: must not be negative, got -3");
  }
}

TEST(Runner, NewSensorOptionsThatBreakARuleNameTheirFlag) {
  frf::LtiPlant plant = thesis_two_mass();
  const auto message = [&](const frf::RunOptions& o) {
    try {
      frf::run_experiment(plant, short_chirp(), o);
    } catch (const frf::InputError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  frf::RunOptions o;
  o.process_snr_db = std::nan("");
  EXPECT_EQ(message(o), "--process-noise-snr-db: must be a number of dB");
  o = {};
  o.velocity_filter_hz = -2.0;
  EXPECT_EQ(message(o), "--velocity-filter-hz: must be positive (or 0: none), got -2");
}

}  // namespace
