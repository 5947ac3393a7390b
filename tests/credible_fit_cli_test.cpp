// SPDX-License-Identifier: GPL-3.0-or-later
// No absurd model file with exit 0 (docs/MATH.md §8.3).
//
// A logger-style speed log of the Appendix C k_g 32 plant at 30 dB once gave J_g 1.4e59 and
// k_l 7.5e204 (rank-deficient Jacobian), written with exit 0: the features had kept a section
// whose damping sat at the fit's bound and paired the wrong lines. Such a section is no longer a
// feature (docs/MATH.md §7), so the same log now gives the plant. And a fit that does not
// describe its FRF is status poor_fit, exit 1, no file, unless --keep-poor asks for one marked
// so, which no controller-side reader accepts.
#include <algorithm>
#include <cmath>
#include <complex>
#include <filesystem>
#include <numbers>
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "cli_fixture.hpp"
#include "frf/error.hpp"
#include "match/params.hpp"

namespace {

using frfkit::test::slurp;

class CredibleFitCli : public frfkit::test::CliTest {
 protected:
  // The logger-style speed log: no metadata, columns time, cur (A, 0.8 N·m/A), speed (rad/s).
  std::string speed_log() const {
    const std::string plant = std::string(FRFKIT_DATASETS) + "/plants/thesis_appendix_c_kg32.json";
    const frfkit::test::CliRun sim =
        run("simulate --plant " + plant +
            " --sweep log --f0 0.2 --f1 40 --duration 90 --fs 1000 --amplitude 0.5"
            " --noise-snr-db 30 --seed 11 --no-metadata --columns t,tau_m,vel_m"
            " --rename t=time,tau_m=cur,vel_m=speed --scale tau_m=0.8 -o " +
            path("drive.csv").string());
    EXPECT_EQ(sim.status, 0) << sim.err;
    return path("drive.csv").string() +
           " --model three_mass --time time --input cur --input-scale 0.8 --output speed"
           " --output-quantity velocity";
  }

  // A two-mass FRF seen through a fourth-order low-pass at 6 Hz, which no two-mass model
  // describes (the fit ends at 8.4 dB / 60 deg rms), on 400 log-spaced lines 0.1–20 Hz with
  // coherence 1.
  std::filesystem::path filtered_frf() const {
    const match::TwoMassParams p{.J_m = 0.006, .J_g = 0.03, .k_g = 5.0, .d_g = 0.03};
    std::string text = "# format: frfkit.frf/1\nfreq_hz,re,im,coherence\n";
    for (int i = 0; i < 400; ++i) {
      const double f = 0.1 * std::pow(200.0, i / 399.0);
      const std::complex<double> s(0.0, 2.0 * std::numbers::pi * f);
      const std::complex<double> lag = 1.0 / (1.0 + s / (2.0 * std::numbers::pi * 6.0));
      const std::complex<double> g = p.motor_frf(s) * lag * lag * lag * lag;
      text += frf::format_double(f) + "," + frf::format_double(g.real()) + "," +
              frf::format_double(g.imag()) + ",1\n";
    }
    return write("filtered.csv", text);
  }
};

// Appendix C k_g 32 (datasets/plants/thesis_appendix_c_kg32.json).
const std::vector<std::pair<std::string, double>> kTruth = {
    {"J_m", 0.006}, {"J_g", 0.030}, {"J_l", 0.060}, {"k_g", 32.0}, {"k_l", 20.0}};

TEST_F(CredibleFitCli, TheSpeedLogThatOnceDivergedGivesThePlantWithAndWithoutABand) {
  const std::string log = speed_log();
  for (const std::string band : {" --band 0.3:35", ""}) {
    const frfkit::test::CliRun r =
        run("identify " + log + band + " --json -o " + path("m.json").string());
    ASSERT_EQ(r.status, 0) << band << "\n" << r.err << r.out;
    const auto model = nlohmann::json::parse(slurp(path("m.json")));
    // Measured: at most 0.8 % (k_g) with the band, 0.9 % without.
    for (const auto& [name, truth] : kTruth) {
      EXPECT_NEAR(model["parameters"][name].get<double>(), truth, 0.01 * truth) << name << band;
    }
  }
}

TEST_F(CredibleFitCli, AFitThatDoesNotDescribeTheFrfIsPoorFitExitOneAndNoFile) {
  const std::string frf = filtered_frf().string();
  const frfkit::test::CliRun r =
      run("match " + frf + " --model two_mass --json -o " + path("m.json").string());
  EXPECT_EQ(r.status, 1) << r.err;
  EXPECT_FALSE(std::filesystem::exists(path("m.json")));
  const auto summary = nlohmann::json::parse(r.out);
  EXPECT_EQ(summary["status"], "poor_fit") << r.out;
  EXPECT_NE(summary["message"].get<std::string>().find("poor fit: rms log error "),
            std::string::npos)
      << r.out;
}

TEST_F(CredibleFitCli, KeepPoorWritesTheModelMarkedSoAndValidateRefusesIt) {
  const std::string frf = filtered_frf().string();
  const frfkit::test::CliRun r =
      run("match " + frf + " --model two_mass --keep-poor -o " + path("m.json").string());
  EXPECT_EQ(r.status, 1) << r.err;
  ASSERT_TRUE(std::filesystem::exists(path("m.json")));
  const std::string text = slurp(path("m.json"));
  EXPECT_EQ(nlohmann::json::parse(text)["fit"]["status"], "poor_fit");
  const auto status_at = static_cast<std::ptrdiff_t>(text.find("\"status\""));
  const auto line = 1 + std::count(text.begin(), text.begin() + status_at, '\n');
  const std::string plant = std::string(FRFKIT_DATASETS) + "/plants/thesis_fig_2_7.json";
  const frfkit::test::CliRun v = run("validate --plant " + plant + " --inverse " +
                                     path("m.json").string() + " -o " + path("v.json").string());
  EXPECT_EQ(v.status, 2);
  EXPECT_EQ(v.err, "frfkit validate: " + path("m.json").string() + ":" + std::to_string(line) +
                       ": fit.status: \"poor_fit\": the model was kept for inspection only "
                       "(--keep-poor), not for a controller\n");
  EXPECT_FALSE(std::filesystem::exists(path("v.json")));
}

}  // namespace
