// SPDX-License-Identifier: GPL-3.0-or-later
// End-to-end tests of `frfkit estimate` and `frfkit features` (docs/FORMATS.md §2, §3, §5).
#include <sys/wait.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "cli_fixture.hpp"
#include "frf/chain.hpp"
#include "frf/frf.hpp"
#include "frf/state_space.hpp"

namespace {

namespace fs = std::filesystem;
using frfkit::test::slurp;

class EstimateCli : public frfkit::test::CliTest {
 protected:
  // A 0.1–20 Hz chirp on the thesis two-mass plant, written by `frfkit simulate`.
  fs::path simulated_log(const std::string& extra = "", const std::string& seconds = "30") const {
    const fs::path log = path("log.csv");
    const std::string plant = std::string(FRFKIT_DATASETS) + "/plants/thesis_fig_2_7.json";
    EXPECT_EQ(run("simulate --plant " + plant + " --duration " + seconds + " --hold foh " + extra +
                  " -o " + log.string())
                  .status,
              0);
    return log;
  }
};

TEST_F(EstimateCli, LogShorterThanOneSegmentIsRejected) {
  const auto log = simulated_log();
  expect_failure("estimate " + log.string() + " --estimator h1 --segment-samples 40000", 2,
                 "frfkit estimate: --segment-samples: 40000 is longer than the record (30000 "
                 "samples)");
}

TEST_F(EstimateCli, ConstantInputColumnIsRejected) {
  std::string text = "# sample_rate_hz: 100\nt,tau_m,acc_m\n";
  for (int k = 0; k < 2000; ++k) {
    text += std::to_string(k * 0.01) + ",0.5," + std::to_string(std::sin(0.1 * k)) + "\n";
  }
  const auto log = write("flat.csv", text);
  expect_failure(
      "estimate " + log.string(), 2,
      "frfkit estimate: " + log.string() + ": input: is constant at 0.5 (no excitation)");
}

TEST_F(EstimateCli, ColumnThatIsNotThereIsNamed) {
  const auto log = simulated_log();
  expect_failure("estimate " + log.string() + " --output acc_x", 2,
                 "frfkit estimate: " + log.string() +
                     ": --output: column 'acc_x' is not in the log (it has t, tau_m, acc_m, "
                     "pos_m, vel_m, pos_l)");
}

TEST_F(EstimateCli, FrfWithNonIncreasingFrequenciesIsRejected) {
  const auto frf = write("bad.csv", "# format: frfkit.frf/1\nfreq_hz,re,im\n1,1,0\n2,1,0\n2,1,0\n");
  expect_failure(
      "features " + frf.string(), 2,
      "frfkit features: " + frf.string() + ":5: freq_hz: frequencies do not increase (2 after 2)");
}

TEST_F(EstimateCli, BandAboveNyquistIsRejected) {
  const auto log = simulated_log();
  ASSERT_EQ(run("estimate " + log.string() + " -o " + path("frf.csv").string()).status, 0);
  expect_failure("features " + path("frf.csv").string() + " --band 1:600", 2,
                 "frfkit features: --band: 1:600 Hz reaches the Nyquist frequency 500 Hz");
}

TEST_F(EstimateCli, FeaturesWithNoPairInBandExitsOneAndWritesNothing) {
  // A rigid body, G = 1/J: no resonance, no anti-resonance.
  std::string text = "# format: frfkit.frf/1\nfreq_hz,re,im,coherence\n";
  for (int i = 1; i <= 200; ++i) text += std::to_string(0.1 * i) + ",27.5,0,1\n";
  const auto frf = write("rigid.csv", text);
  const frfkit::test::CliRun r =
      run("features " + frf.string() + " -o " + path("out.file").string());
  EXPECT_EQ(r.status, 1);
  EXPECT_EQ(r.err.rfind("frfkit features: no_pair_in_band: ", 0), 0U) << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  EXPECT_FALSE(fs::exists(path("out.file")));
}

TEST_F(EstimateCli, EstimateThenFeaturesFindsTheThesisPair) {
  // The experiment: a 60 s chirp at 40 dB output SNR, foh.
  const auto log = simulated_log("--noise-snr-db 40 --seed 5", "60");
  ASSERT_EQ(
      run("estimate " + log.string() + " --estimator lpm -o " + path("frf.csv").string()).status,
      0);
  const frf::Frf est = frf::read_frf(path("frf.csv").string());
  EXPECT_EQ(frf::find_meta(est.metadata, "hold"), "foh");
  const frfkit::test::CliRun r = run("features " + path("frf.csv").string() + " --band 0.2:20 -o " +
                                     path("feat.json").string() + " --json");
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(nlohmann::json::parse(r.out)["status"], "ok");
  const auto feat = nlohmann::json::parse(slurp(path("feat.json")));
  ASSERT_EQ(feat["resonances"].size(), 1U);
  ASSERT_EQ(feat["anti_resonances"].size(), 1U);
  // docs/MATH.md §2: ω_z = √(k_g/J_g), ω_p = √(k_g (J_m+J_g)/(J_m J_g)).
  const double wz = std::sqrt(5.0 / 0.03);
  const double wp = std::sqrt(5.0 * 0.036 / (0.006 * 0.03));
  EXPECT_NEAR(feat["anti_resonances"][0]["omega_rad_s"].get<double>(), wz, 0.005 * wz);
  EXPECT_NEAR(feat["resonances"][0]["omega_rad_s"].get<double>(), wp, 0.005 * wp);
  EXPECT_NEAR(feat["dc_gain"].get<double>(), 1.0 / 0.036, 0.01 / 0.036);
}

TEST_F(EstimateCli, AnLpmEstimateStatesThePolesOfItsOwnFitThatRefinedIt) {
  // docs/MATH.md §6.6, docs/FORMATS.md §2: the two-mass plant's one resonance,
  // ω_p = √(k_g (J_m+J_g)/(J_m J_g)) = 31.6 rad/s (5.03 Hz), as f_hz:ζ, from its own two_mass fit
  // (the three-mass one finds no second pair).
  const auto log = simulated_log("--noise-snr-db 40 --seed 5", "60");
  ASSERT_EQ(run("estimate " + log.string() + " -o " + path("frf.csv").string()).status, 0);
  const frf::Frf est = frf::read_frf(path("frf.csv").string());
  EXPECT_EQ(frf::find_meta(est.metadata, "estimator"), "lpm");
  const auto from = frf::find_meta(est.metadata, "lpm_poles_from");
  ASSERT_TRUE(from.has_value());
  EXPECT_EQ(from->rfind("two_mass fit, ", 0), 0U) << *from;
  const std::string poles = frf::find_meta(est.metadata, "lpm_poles").value_or("");
  const std::size_t colon = poles.find(':');
  ASSERT_NE(colon, std::string::npos) << poles;
  const double wp = std::sqrt(5.0 * 0.036 / (0.006 * 0.03));
  EXPECT_NEAR(std::stod(poles.substr(0, colon)) * 2.0 * M_PI, wp, 1e-3 * wp);
  EXPECT_EQ(poles.find(' '), std::string::npos) << "one pole: " << poles;

  ASSERT_EQ(
      run("estimate " + log.string() + " --lpm-poles none -o " + path("plain.csv").string()).status,
      0);
  const frf::Frf plain = frf::read_frf(path("plain.csv").string());
  EXPECT_EQ(frf::find_meta(plain.metadata, "lpm_poles"), std::nullopt);
  EXPECT_EQ(frf::find_meta(plain.metadata, "lpm_poles_from"), std::nullopt);

  const frfkit::test::CliRun bad =
      run("estimate " + log.string() + " --lpm-poles maybe -o " + path("bad.csv").string());
  EXPECT_EQ(bad.status, 2);
  EXPECT_NE(bad.err.find("--lpm-poles"), std::string::npos) << bad.err;
  EXPECT_FALSE(fs::exists(path("bad.csv")));
}

}  // namespace
