// SPDX-License-Identifier: GPL-3.0-or-later
// End-to-end tests of the frfkit command line (docs/FORMATS.md §5): exit codes, one-line errors
// naming file, line and field, and no output file after bad input.
#include <sys/wait.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "cli_fixture.hpp"
#include "frf/chain.hpp"
#include "frf/excitation.hpp"
#include "frf/lti_plant.hpp"
#include "frf/runner.hpp"
#include "frf/time_log.hpp"

namespace {

namespace fs = std::filesystem;
using frfkit::test::CliRun;
using frfkit::test::slurp;

class Cli : public frfkit::test::CliTest {
 protected:
  void expect_bad_input(const std::string& args, const std::string& message) const {
    expect_failure(args, 2, message);
  }

  std::string plant_file(const std::string& parameters, const std::string& model = "two_mass") {
    return write("plant.json", "{\n  \"format\": \"frfkit.model/1\",\n  \"model\": \"" + model +
                                   "\",\n  \"parameters\": {\n" + parameters + "\n  }\n}\n")
        .string();
  }
};

const std::string kTwoMass =
    "    \"J_m\": 0.006,\n    \"J_g\": 0.030,\n    \"k_g\": 5.0,\n    \"d_g\": 0.030";

TEST_F(Cli, ModelFileMissingAParameterIsRejectedNamingTheKey) {
  const std::string p = plant_file("    \"J_m\": 0.006,\n    \"J_g\": 0.030,\n    \"d_g\": 0.030");
  expect_bad_input("simulate --duration 4 --plant " + p,
                   "frfkit simulate: " + p + ":4: parameters.k_g: missing");
}

TEST_F(Cli, NonPositiveInertiaIsRejectedWithItsLine) {
  const std::string p =
      plant_file("    \"J_m\": 0.006,\n    \"J_g\": -0.03,\n    \"k_g\": 5.0,\n    \"d_g\": 0.030");
  expect_bad_input("simulate --duration 4 --plant " + p,
                   "frfkit simulate: " + p + ":6: parameters.J_g: must be positive, got -0.03");
}

TEST_F(Cli, ZeroInertiaIsRejectedToo) {
  const std::string p =
      plant_file("    \"J_m\": 0,\n    \"J_g\": 0.03,\n    \"k_g\": 5.0,\n    \"d_g\": 0.030");
  expect_bad_input("response --plant " + p,
                   "frfkit response: " + p + ":5: parameters.J_m: must be positive, got 0");
}

TEST_F(Cli, UnknownModelIsRejected) {
  const std::string p = plant_file(kTwoMass, "four_mass");
  expect_bad_input("simulate --duration 4 --plant " + p,
                   "frfkit simulate: " + p +
                       ":3: model: unknown model 'four_mass' (expected two_mass, three_mass, "
                       "multi_mass or beam_fem)");
}

TEST_F(Cli, ChirpAtOrAboveNyquistIsRejected) {
  const std::string p = plant_file(kTwoMass);
  expect_bad_input("simulate --plant " + p + " --fs 1000 --f1 500",
                   "frfkit simulate: --f1: must be below the Nyquist frequency 500 Hz, got 500");
  expect_bad_input("excite --fs 200 --f1 150",
                   "frfkit excite: --f1: must be below the Nyquist frequency 100 Hz, got 150");
}

TEST_F(Cli, StartFrequencyNotBelowEndFrequencyIsRejected) {
  const std::string p = plant_file(kTwoMass);
  expect_bad_input("simulate --plant " + p + " --f0 20 --f1 20",
                   "frfkit simulate: --f1: must be above --f0 (20 Hz), got 20");
  expect_bad_input("excite --excitation multisine --f0 5 --f1 2",
                   "frfkit excite: --f1: must be above --f0 (5 Hz), got 2");
}

TEST_F(Cli, LogWithNanIsRejectedNamingLineAndColumn) {
  const std::string p = plant_file(kTwoMass);
  const auto log = write("exc.csv", "# format: frfkit.log/1\nt,tau_m\n0,0\n0.001,nan\n0.002,1\n");
  expect_bad_input("simulate --plant " + p + " --excitation-file " + log.string(),
                   "frfkit simulate: " + log.string() + ":4: tau_m: nan is not a finite number");
}

TEST_F(Cli, LogWithTextInANumberIsRejected) {
  const std::string p = plant_file(kTwoMass);
  const auto log = write("exc.csv", "t,tau_m\n0,0\n0.001,0.5\n0.002,abc\n");
  expect_bad_input("simulate --plant " + p + " --excitation-file " + log.string(),
                   "frfkit simulate: " + log.string() + ":4: tau_m: 'abc' is not a number");
}

TEST_F(Cli, LogWithAWrongFieldCountIsRejected) {
  const std::string p = plant_file(kTwoMass);
  const auto log = write("exc.csv", "# sample_rate_hz: 1000\nt,tau_m\n0,0\n0.001,0.5,7\n");
  expect_bad_input("simulate --plant " + p + " --excitation-file " + log.string(),
                   "frfkit simulate: " + log.string() + ":4: row: expected 2 fields, got 3");
}

TEST_F(Cli, LogWhoseTimeDoesNotIncreaseIsRejected) {
  const std::string p = plant_file(kTwoMass);
  const auto log = write("exc.csv", "t,tau_m\n0,0\n0.001,0.5\n0.001,0.25\n");
  expect_bad_input(
      "simulate --plant " + p + " --excitation-file " + log.string(),
      "frfkit simulate: " + log.string() + ":4: t: time does not increase (0.001 after 0.001)");
}

TEST_F(Cli, FirstOrderHoldInClosedLoopIsRejected) {
  const std::string p = plant_file(kTwoMass);
  expect_bad_input("simulate --plant " + p + " --hold foh --closed-loop",
                   "frfkit simulate: --hold: foh needs the next torque sample, so it is open loop "
                   "only (use zoh with --closed-loop)");
}

TEST_F(Cli, UnknownFlagIsAUsageError) {
  const CliRun r = run("simulate --no-such-flag");
  EXPECT_EQ(r.status, 2);
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  EXPECT_NE(r.err.find("--no-such-flag"), std::string::npos) << r.err;
}

TEST_F(Cli, SimulateWritesTheLogTheLibraryComputes) {
  const std::string p = plant_file(kTwoMass);
  const CliRun r = run("simulate --plant " + p + " --duration 3 --fade 0.5 --hold foh -o " +
                       path("log.csv").string() + " --json");
  ASSERT_EQ(r.status, 0) << r.err;
  const auto summary = nlohmann::json::parse(r.out);
  EXPECT_EQ(summary["status"], "ok");
  EXPECT_EQ(summary["samples"], 3000);
  EXPECT_EQ(summary["hold"], "foh");

  const frf::TimeLog log = frf::read_log(path("log.csv").string());
  EXPECT_EQ(log.names,
            (std::vector<std::string>{"t", "tau_m", "acc_m", "pos_m", "vel_m", "pos_l"}));
  EXPECT_EQ(log.meta("hold"), "foh");
  EXPECT_EQ(log.meta("plant"), "plant two_mass");
  EXPECT_EQ(log.meta("excitation"),
            "chirp linear f0_hz=0.1 f1_hz=20 duration_s=3 amplitude_Nm=0.5 fade_s=0.5");

  frf::ChirpOptions chirp;
  chirp.duration_s = 3;
  chirp.fade_s = 0.5;
  const std::vector<double> tau = frf::chirp(chirp, 1000.0);
  frf::LtiPlant plant(frf::decoupled_state_space(frf::two_mass_chain(
                          {.J_m = 0.006, .J_g = 0.03, .k_g = 5.0, .d_g = 0.03})),
                      frf::kChainOutputs, {1000.0, frf::Hold::foh, true});
  const frf::RunResult expected = frf::run_experiment(plant, tau, {});
  ASSERT_EQ(expected.status, frf::RunResult::Status::ok);
  for (const std::string c : {"tau_m", "acc_m", "pos_m", "vel_m", "pos_l"}) {
    EXPECT_EQ(log.column(c), expected.log.column(c)) << c;  // bit-exact through the file
  }
}

TEST_F(Cli, ClosedLoopSimulationLogsTheReference) {
  const std::string p = plant_file(kTwoMass);
  const CliRun r = run("simulate --plant " + p +
                       " --duration 4 --closed-loop --inject reference --amplitude 0.01 -o " +
                       path("log.csv").string());
  ASSERT_EQ(r.status, 0) << r.err;
  const frf::TimeLog log = frf::read_log(path("log.csv").string());
  ASSERT_TRUE(log.has("ref"));
  EXPECT_EQ(log.meta("injection"), "reference");
  // A 1 Hz servo follows a slow reference: the motor angle stays within the reference's range.
  double peak_ref = 0.0, peak_pos = 0.0;
  for (std::size_t k = 0; k < log.rows(); ++k) {
    peak_ref = std::max(peak_ref, std::abs(log.column("ref")[k]));
    peak_pos = std::max(peak_pos, std::abs(log.column("pos_m")[k]));
  }
  EXPECT_NEAR(peak_ref, 0.01, 1e-6);
  EXPECT_GT(peak_pos, 0.0);
  EXPECT_LT(peak_pos, 2.0 * peak_ref);
}

TEST_F(Cli, SimulateWritesADriveLoggerFileAsTheLibraryLaysItOut) {
  const std::string p = plant_file(kTwoMass);
  ASSERT_EQ(run("simulate --plant " + p +
                " --duration 2 --encoder-counts 4096 --no-metadata --columns t,tau_m,pos_m"
                " --rename t=time,tau_m=iq,pos_m=enc"
                " --scale tau_m=0.5,pos_m=1.5339807878856412e-03 --digits 6 -o " +
                path("log.csv").string())
                .status,
            0);
  frf::ChirpOptions chirp;
  chirp.duration_s = 2;
  frf::LtiPlant plant(frf::decoupled_state_space(frf::two_mass_chain(
                          {.J_m = 0.006, .J_g = 0.03, .k_g = 5.0, .d_g = 0.03})),
                      frf::kChainOutputs, {1000.0, frf::Hold::zoh, true});
  frf::RunOptions run_options;
  run_options.encoder_counts = 4096;
  const frf::RunResult expected =
      frf::run_experiment(plant, frf::chirp(chirp, 1000.0), run_options);
  ASSERT_EQ(expected.status, frf::RunResult::Status::ok);
  const std::string text = slurp(path("log.csv"));
  std::istringstream lines(text);
  std::string line;
  ASSERT_TRUE(std::getline(lines, line));
  EXPECT_EQ(line, "time,iq,enc");
  const double q = 2.0 * std::numbers::pi / 4096.0;
  const std::vector<double>& tau = expected.log.column("tau_m");
  const std::vector<double>& pos = expected.log.column("pos_m");
  std::size_t k = 0;
  for (; std::getline(lines, line); ++k) {
    ASSERT_LT(k, pos.size());
    const std::size_t c1 = line.find(','), c2 = line.rfind(',');
    const std::string iq = line.substr(c1 + 1, c2 - c1 - 1), enc = line.substr(c2 + 1);
    // iq = tau_m / 0.5 to 6 digits; enc the whole count, written as an integer.
    EXPECT_NEAR(std::stod(iq), tau[k] / 0.5, 5e-6 * std::abs(tau[k] / 0.5)) << line;
    EXPECT_EQ(enc, std::to_string(std::lround(pos[k] / q))) << line;
  }
  EXPECT_EQ(k, pos.size());
  EXPECT_GT(std::lround(pos.back() / q), 50);  // the angle moved by many counts (69 at the end)
}

TEST_F(Cli, SimulateRejectsBadLayoutFlagsNamingTheFlag) {
  const std::string p = plant_file(kTwoMass);
  const std::string sim = "simulate --duration 2 --plant " + p;
  expect_bad_input(sim + " --digits 18",
                   "frfkit simulate: --digits: must be from 1 to 17 (0: shortest round trip), "
                   "got 18");
  expect_bad_input(sim + " --scale pos_m=abc",
                   "frfkit simulate: --scale: pos_m: 'abc' is not a number");
  expect_bad_input(sim + " --scale pos_m=0",
                   "frfkit simulate: --scale: pos_m: the factor must be a non-zero number, got 0");
  expect_bad_input(sim + " --rename tau_m",
                   "frfkit simulate: --rename: 'tau_m' is not COLUMN=VALUE");
  expect_bad_input(sim + " --rename =iq", "frfkit simulate: --rename: '=iq' is not COLUMN=VALUE");
  expect_bad_input(sim + " --rename pos_m=enc --rename pos_m=angle",
                   "frfkit simulate: --rename: column 'pos_m' is given twice");
  expect_bad_input(sim + " --columns t,enc",
                   "frfkit simulate: --columns: no column 'enc' in the log (it has t, tau_m, "
                   "acc_m, pos_m, vel_m, pos_l)");
}

TEST_F(Cli, ExciteWritesTimeAndTorqueOnly) {
  const CliRun r = run("excite --duration 2 --fs 500 --f1 50 -o " + path("exc.csv").string());
  ASSERT_EQ(r.status, 0) << r.err;
  const frf::TimeLog log = frf::read_log(path("exc.csv").string());
  EXPECT_EQ(log.names, (std::vector<std::string>{"t", "tau_m"}));
  EXPECT_EQ(log.rows(), 1000U);
  EXPECT_EQ(log.meta("sample_rate_hz"), "500");
}

TEST_F(Cli, ResponseWritesTheExactFrfOfTheTwoMassPlant) {
  const std::string p = plant_file(kTwoMass);
  const CliRun r =
      run("response --plant " + p + " --f0 1 --f1 10 --points 3 -o " + path("frf.csv").string());
  ASSERT_EQ(r.status, 0) << r.err;
  std::istringstream in(slurp(path("frf.csv")));
  std::string line;
  std::vector<std::string> rows;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    rows.push_back(line);
  }
  ASSERT_EQ(rows.size(), 4U);
  EXPECT_EQ(rows[0], "freq_hz,re,im,mag_db,phase_deg,coherence");
  // docs/MATH.md §2 at f = 1 Hz: G = (J_g s² + d_g s + k_g) / (J_m J_g s² + (J_m+J_g)(d_g s +
  // k_g)).
  const std::complex<double> s(0.0, 2.0 * M_PI);
  const std::complex<double> G =
      (0.03 * s * s + 0.03 * s + 5.0) / (0.006 * 0.03 * s * s + 0.036 * (0.03 * s + 5.0));
  double f = 0, re = 0, im = 0;
  char comma = 0;
  std::istringstream row(rows[1]);
  row >> f >> comma >> re >> comma >> im;
  EXPECT_DOUBLE_EQ(f, 1.0);
  EXPECT_NEAR(re, G.real(), 1e-12 * std::abs(G));
  EXPECT_NEAR(im, G.imag(), 1e-12 * std::abs(G));
}

TEST_F(Cli, SimulateOfTheBundledTwoMassPlantStartsAsTheFormatsExample) {
  const CliRun r = run("simulate --plant " + std::string(FRFKIT_DATASETS) +
                       "/plants/thesis_fig_2_7.json --json -o " + path("demo.csv").string());
  ASSERT_EQ(r.status, 0) << r.err;
  const auto summary = nlohmann::json::parse(r.out);
  EXPECT_EQ(summary["plant"], "thesis_fig_2_7 two_mass");
  EXPECT_EQ(summary["samples"], 60000);
  // docs/FORMATS.md §1's example rows are the start of this very log.
  const frf::TimeLog log = frf::read_log(path("demo.csv").string());
  EXPECT_NEAR(log.column("acc_m")[1], 1.29407e-07, 1e-12);
  EXPECT_NEAR(log.column("pos_l")[2], 2.2432e-17, 1e-21);
}

}  // namespace

namespace {

TEST_F(Cli, ExternalPlantInClosedLoopNeedsServoGains) {
  expect_bad_input(
      std::string("simulate --plant-command '") + FRFKIT_TEST_PLANT + "' --closed-loop",
      "frfkit simulate: --servo-kp: an external plant in closed loop needs "
      "--servo-kp and --servo-kd");
}

TEST_F(Cli, ExternalPlantGivesTheLogOfTheSamePlantInProcess) {
  // The test plant program simulates the Fig 2.7 plant (zoh) behind the docs/FORMATS.md §9
  // protocol.
  const std::string plant = std::string(FRFKIT_DATASETS) + "/plants/thesis_fig_2_7.json";
  ASSERT_EQ(run(std::string("simulate --plant-command '") + FRFKIT_TEST_PLANT +
                "' --duration 3 -o " + path("ext.csv").string())
                .status,
            0);
  ASSERT_EQ(
      run("simulate --plant " + plant + " --duration 3 -o " + path("own.csv").string()).status, 0);
  const frf::TimeLog ext = frf::read_log(path("ext.csv").string());
  const frf::TimeLog own = frf::read_log(path("own.csv").string());
  for (const std::string c : {"tau_m", "acc_m", "pos_m", "vel_m", "pos_l"}) {
    EXPECT_EQ(ext.column(c), own.column(c)) << c;
  }
}

}  // namespace
