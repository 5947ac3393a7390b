// SPDX-License-Identifier: GPL-3.0-or-later
// End-to-end tests of `frfkit simulate`'s drive and sensor flags (docs/FORMATS.md §5): a
// voltage-commanded motor, the velocity filter, process noise and a link encoder, and a
// one-line error naming the flag, with nothing written, for each flag's bad input.
#include <cmath>
#include <filesystem>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "cli_fixture.hpp"
#include "frf/time_log.hpp"

namespace {

using frfkit::test::slurp;

const std::string kPlant = std::string(FRFKIT_DATASETS) + "/plants/thesis_fig_2_7.json";

class SimulateDriveCli : public frfkit::test::CliTest {
 protected:
  /// `simulate` on the thesis two-mass plant with `args`; expects success and reads the log.
  frf::TimeLog simulated(const std::string& args, const std::string& name = "log.csv") const {
    const frfkit::test::CliRun r =
        run("simulate --plant " + kPlant + " " + args + " -o " + path(name).string());
    EXPECT_EQ(r.status, 0) << r.err;
    return frf::read_log(path(name).string());
  }

  void expect_bad(const std::string& args, const std::string& message) const {
    expect_failure("simulate --plant " + kPlant + " --duration 2 " + args, 2,
                   "frfkit simulate: " + message);
  }
};

TEST_F(SimulateDriveCli, VoltageDriveLogsTheVoltageAndTheCurrentInPlaceOfTheTorque) {
  const frf::TimeLog log = simulated("--duration 10 --voltage-drive 1,0.002,0.3 --amplitude 2");
  EXPECT_EQ(log.names,
            (std::vector<std::string>{"t", "u", "i_m", "acc_m", "pos_m", "vel_m", "pos_l"}));
  EXPECT_EQ(log.meta("drive"), "voltage R=1 L=0.002 K=0.3");
  EXPECT_EQ(log.meta("hold"), "foh");  // the torque K i_m's; the voltage is held
  // The current lags the voltage by L/R = 2 ms and stays near u/R at these low frequencies.
  double peak = 0.0;
  for (const double i : log.column("i_m")) peak = std::max(peak, std::abs(i));
  EXPECT_GT(peak, 0.5);
  EXPECT_LT(peak, 2.5);
}

TEST_F(SimulateDriveCli, CurrentOfAVoltageDriveLogIdentifiesThePlant) {
  // i_m → acc_m is K G with the current linear between samples (docs/MATH.md §6.4; the log says
  // hold: foh): identify with the torque constant gives the plant's parameters. Worst measured
  // error: 2.5e-4 (d_g).
  simulated("--voltage-drive 1,0.002,0.3 --duration 30 --amplitude 2");
  const frfkit::test::CliRun r =
      run("identify " + path("log.csv").string() +
          " --input i_m --torque-constant 0.3 --model two_mass --band 0.2:15 -o " +
          path("m.json").string());
  ASSERT_EQ(r.status, 0) << r.err;
  const auto truth = nlohmann::json::parse(slurp(kPlant))["parameters"];
  const auto got = nlohmann::json::parse(slurp(path("m.json")))["parameters"];
  for (const auto& [name, value] : truth.items()) {
    EXPECT_NEAR(got[name].get<double>(), value.get<double>(), 2e-3 * value.get<double>()) << name;
  }
}

TEST_F(SimulateDriveCli, ProcessNoiseLeavesTheLoggedTorqueAndIsRecordedInTheMetadata) {
  const frf::TimeLog clean = simulated("--duration 10", "clean.csv");
  const frf::TimeLog noisy = simulated("--duration 10 --process-noise-snr-db 20 --seed 4");
  EXPECT_EQ(noisy.column("tau_m"), clean.column("tau_m"));
  EXPECT_NE(noisy.column("acc_m"), clean.column("acc_m"));
  EXPECT_EQ(noisy.meta("process_noise_snr_db"), "20");
  EXPECT_EQ(noisy.meta("seed"), "4");
}

TEST_F(SimulateDriveCli, VelocityFilterAndLinkEncoderAreRecordedInTheMetadata) {
  const frf::TimeLog log =
      simulated("--duration 10 --velocity-filter-hz 40 --link-encoder-counts 1024");
  EXPECT_EQ(log.meta("velocity_filter_hz"), "40");
  EXPECT_EQ(log.meta("link_encoder_counts"), "1024");
  const double q = 2.0 * 3.141592653589793 / 1024.0;
  for (const double p : log.column("pos_l")) EXPECT_NEAR(p / q, std::round(p / q), 1e-6);
}

TEST_F(SimulateDriveCli, BadVoltageDriveIsRejectedNamingTheFlag) {
  expect_bad("--voltage-drive -1,0.002,0.3", "--voltage-drive: R must be positive, got -1");
  expect_bad("--voltage-drive 1,0.002",
             "--voltage-drive: expected R,L,K (ohm, henry, N·m/A), got 2 values");
  expect_bad("--voltage-drive 1,0.002,0.3 --closed-loop",
             "--voltage-drive: is open loop only (the servo commands torque), drop --closed-loop");
  expect_bad("--voltage-drive 1,0.002,0.3 --hold foh",
             "--hold: with --voltage-drive the voltage is held (zoh) and the current, continuous, "
             "drives the plant (hold: foh in the log); drop --hold foh");
}

TEST_F(SimulateDriveCli, BadVelocityFilterIsRejectedNamingTheFlag) {
  expect_bad("--velocity-filter-hz 600",
             "--velocity-filter-hz: must be below fs/2 = 500 Hz, got 600");
  expect_bad("--velocity-filter-hz -1",
             "--velocity-filter-hz: must be positive (or 0: none), got -1");
}

TEST_F(SimulateDriveCli, BadProcessNoiseIsRejectedNamingTheFlag) {
  expect_bad("--process-noise-snr-db -inf", "--process-noise-snr-db: must be a number of dB");
}

TEST_F(SimulateDriveCli, BadLinkEncoderIsRejectedNamingTheFlag) {
  expect_bad("--link-encoder-counts -5", "--link-encoder-counts: must not be negative, got -5");
}

}  // namespace
