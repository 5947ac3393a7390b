// SPDX-License-Identifier: GPL-3.0-or-later
// The realistic logs of the real-logs issue, made with frfkit's own runner and identified with
// `identify`'s defaults plus only what a user knows of the drive (which column is the current,
// the torque constant): a voltage-commanded motor, a current input, encoder quantisation, a
// filtered speed channel, excitation band-limited with noise outside the band, an odd multisine,
// closed loop with process noise — all at 40 dB and without metadata. Each asserts the pairs
// the model was matched to (against the chain's own zeros and poles) and every parameter.
#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "chain_truth.hpp"
#include "cli_fixture.hpp"
#include "frf/model_file.hpp"

namespace {

using frfkit::test::CliRun;

struct RealisticCase {
  const char* name;
  const char* plant;      // datasets/plants/<plant>.json
  const char* model;      // two_mass or three_mass
  std::string simulate;   // flags beyond --plant, --noise-snr-db 40, --no-metadata
  std::string identify;   // flags beyond --model
  const char* estimator;  // what auto must choose
  // Tolerances near the worst errors measured (in the comments); the issue asks 0.5 % and 3 %.
  double pair_tolerance;
  double parameter_tolerance;
};

const std::vector<RealisticCase>& cases() {
  static const std::vector<RealisticCase> all = {
      // A voltage-commanded motor (R 1 Ω, L 2 mH, K 0.3 N·m/A: electrical lag and back-EMF),
      // identified from its current with the torque constant.
      // Measured: pairs 0.09 %, parameters 1.3 % (d_g).
      {"voltage_drive", "thesis_fig_2_7", "two_mass",
       "--voltage-drive 1,0.002,0.3 --noise-snr-db 40 --seed 11",
       "--input i_m --torque-constant 0.3 --input-unit A", "lpm", 0.0015, 0.02},
      // The same with a torque disturbance at the plant (20 dB): the back-EMF makes the current
      // answer it, so the voltage is the reference of an indirect (closed-loop) estimate.
      // Measured: pairs 0.05 %, parameters 1.9 % (d_g).
      {"voltage_drive_process_noise", "thesis_fig_2_7", "two_mass",
       "--voltage-drive 1,0.002,0.3 --process-noise-snr-db 20 --noise-snr-db 40 --seed 12",
       "--input i_m --torque-constant 0.3 --input-unit A --reference u", "lpm_closed_loop", 0.001,
       0.025},
      // A current input (iq, A) with a torque constant of 0.25 N·m/A, the angle from a
      // 4096-count encoder the only output (its quantisation is the noise).
      // Measured: pairs 0.006 %, parameters 0.02 %.
      {"current_encoder", "thesis_fig_2_7", "two_mass",
       "--encoder-counts 4096 --columns t,tau_m,pos_m --rename tau_m=iq --scale tau_m=0.25 "
       "--seed 13",
       "--input iq --torque-constant 0.25 --input-unit A", "lpm", 0.0002, 0.0005},
      // A drive's speed filtered at 20 Hz beside a 20000-count encoder angle: the angle is
      // taken. (White noise at 40 dB of a drifting angle's rms would bury its response above
      // 1.4 Hz: identify then reports no_pair_in_band and writes nothing.)
      // Measured: pairs 0.003 %, parameters 0.08 %.
      {"filtered_speed", "thesis_fig_2_7", "two_mass",
       "--velocity-filter-hz 20 --encoder-counts 20000 --columns t,tau_m,vel_m,pos_m --seed 14", "",
       "lpm", 0.0001, 0.0015},
      // 0.5–30 Hz at 2 kHz, noise on input and output to 1 kHz: the band comes from the input.
      // Measured: pairs 0.03 %, parameters 0.12 %.
      {"band_limited", "thesis_fig_2_7", "two_mass",
       "--fs 2000 --f0 0.5 --f1 30 --noise-snr-db 40 --input-noise-snr-db 40 --seed 15", "", "lpm",
       0.0005, 0.002},
      // An odd multisine played five times: estimated per period on its odd lines.
      // Measured: pairs 0.08 %, parameters 0.25 %.
      {"odd_multisine", "thesis_fig_2_7", "two_mass",
       "--excitation multisine --odd-lines --f0 0.5 --f1 30 --duration 10 --periods 5 "
       "--noise-snr-db 40 --seed 16",
       "", "periodic", 0.0015, 0.004},
      // Closed loop, the servo running, a 20 dB torque disturbance the servo answers.
      // Measured: pairs 0.13 %, parameters 0.21 %.
      {"closed_loop_process_noise", "thesis_fig_2_7", "two_mass",
       "--closed-loop --process-noise-snr-db 20 --noise-snr-db 40 --seed 17", "", "lpm_closed_loop",
       0.002, 0.004},
      // The three-mass plant as a drive logs it: current, 4096-count encoder angle, zoh.
      // Measured: pairs 0.02 %, parameters 0.09 %.
      {"three_mass_current_encoder", "thesis_fig_2_10", "three_mass",
       "--encoder-counts 4096 --columns t,tau_m,pos_m --rename tau_m=iq --scale tau_m=0.25 "
       "--seed 18",
       "--input iq --torque-constant 0.25 --input-unit A", "lpm", 0.0003, 0.0015},
      // The three-mass plant in closed loop, excited at the reference, with process noise.
      // Measured: pairs 0.16 %, parameters 0.72 % (d_g).
      {"three_mass_closed_loop", "thesis_fig_2_10", "three_mass",
       "--closed-loop --inject reference --process-noise-snr-db 20 --noise-snr-db 40 --seed 19", "",
       "lpm_closed_loop", 0.0025, 0.011},
  };
  return all;
}

class RealisticLogs : public frfkit::test::CliTest,
                      public ::testing::WithParamInterface<RealisticCase> {};

std::string plant_file(const char* plant) {
  return std::string(FRFKIT_DATASETS) + "/plants/" + plant + ".json";
}

TEST_P(RealisticLogs, PairsAndParametersOfIdentifyDefaults) {
  const RealisticCase& c = GetParam();
  const std::string plant = plant_file(c.plant);
  const CliRun sim = run("simulate --plant " + plant + " --no-metadata " + c.simulate + " -o " +
                         path("log.csv").string());
  ASSERT_EQ(sim.status, 0) << sim.err;
  const CliRun id = run("identify " + path("log.csv").string() + " --model " + c.model + " " +
                        c.identify + " -o " + path("m.json").string());
  ASSERT_EQ(id.status, 0) << id.out << id.err;
  EXPECT_NE(id.err.find(std::string("estimated by ") + c.estimator + " "), std::string::npos)
      << id.err;
  const auto model = nlohmann::json::parse(frfkit::test::slurp(path("m.json")));
  const auto truth = nlohmann::json::parse(frfkit::test::slurp(plant))["parameters"];
  for (const auto& [name, value] : truth.items()) {
    const double fitted = model["parameters"][name].get<double>();
    EXPECT_NEAR(fitted / value.get<double>(), 1.0, c.parameter_tolerance) << name;
  }
  std::vector<frfkit::test::Truth> zeros, poles;
  frfkit::test::chain_pairs(frf::read_plant_model(plant).chain, zeros, poles);
  const auto& anti = model["matched"]["anti_resonances_rad_s"];
  const auto& res = model["matched"]["resonances_rad_s"];
  ASSERT_EQ(anti.size(), zeros.size());
  ASSERT_EQ(res.size(), poles.size());
  for (std::size_t i = 0; i < zeros.size(); ++i) {
    EXPECT_NEAR(anti[i].get<double>() / zeros[i].omega, 1.0, c.pair_tolerance) << "zero " << i;
    EXPECT_NEAR(res[i].get<double>() / poles[i].omega, 1.0, c.pair_tolerance) << "pole " << i;
  }
}

INSTANTIATE_TEST_SUITE_P(Drives, RealisticLogs, ::testing::ValuesIn(cases()),
                         [](const auto& test) { return std::string(test.param.name); });

}  // namespace
