// SPDX-License-Identifier: GPL-3.0-or-later
// End-to-end tests of `frfkit estimate` and `frfkit features` (FORMATS.md §2, §3, §5).
#include <sys/wait.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "frf/chain.hpp"
#include "frf/frf.hpp"
#include "frf/state_space.hpp"

namespace {

namespace fs = std::filesystem;

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

class EstimateCli : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("frfkit_est_" +
            std::string(::testing::UnitTest::GetInstance()->current_test_info()->name()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  fs::path path(const std::string& name) const { return dir_ / name; }
  fs::path write(const std::string& name, const std::string& text) const {
    std::ofstream(path(name), std::ios::binary) << text;
    return path(name);
  }
  int run(const std::string& args, std::string* err = nullptr, std::string* out = nullptr) const {
    const std::string cmd = std::string(FRFKIT_CLI) + " " + args + " >" +
                            path("stdout.txt").string() + " 2>" + path("stderr.txt").string();
    const int rc = std::system(cmd.c_str());
    if (err != nullptr) *err = slurp(path("stderr.txt"));
    if (out != nullptr) *out = slurp(path("stdout.txt"));
    return WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
  }
  void expect_exit(const std::string& args, int status, const std::string& message) const {
    std::string err;
    EXPECT_EQ(run(args + " -o " + path("out.file").string(), &err), status) << args;
    EXPECT_EQ(err, message + "\n") << args;
    EXPECT_FALSE(fs::exists(path("out.file"))) << args;
  }
  // A 0.1–20 Hz chirp on the thesis two-mass plant, written by `frfkit simulate`.
  fs::path simulated_log(const std::string& extra = "", const std::string& seconds = "30") const {
    const fs::path log = path("log.csv");
    const std::string plant = std::string(FRFKIT_DATASETS) + "/plants/thesis_fig_2_7.json";
    EXPECT_EQ(run("simulate --plant " + plant + " --duration " + seconds + " --hold foh " + extra +
                  " -o " + log.string()),
              0);
    return log;
  }
  fs::path dir_;
};

TEST_F(EstimateCli, LogShorterThanOneSegmentIsRejected) {
  const auto log = simulated_log();
  expect_exit("estimate " + log.string() + " --segment-samples 40000", 2,
              "frfkit estimate: --segment-samples: 40000 is longer than the record (30000 "
              "samples)");
}

TEST_F(EstimateCli, ConstantInputColumnIsRejected) {
  std::string text = "# sample_rate_hz: 100\nt,tau_m,acc_m\n";
  for (int k = 0; k < 2000; ++k) {
    text += std::to_string(k * 0.01) + ",0.5," + std::to_string(std::sin(0.1 * k)) + "\n";
  }
  const auto log = write("flat.csv", text);
  std::string err;
  EXPECT_EQ(run("estimate " + log.string() + " -o " + path("out.file").string(), &err), 2);
  EXPECT_NE(err.find("input"), std::string::npos) << err;
  EXPECT_EQ(std::count(err.begin(), err.end(), '\n'), 1) << err;
  EXPECT_FALSE(fs::exists(path("out.file")));
}

TEST_F(EstimateCli, ColumnThatIsNotThereIsNamed) {
  const auto log = simulated_log();
  expect_exit("estimate " + log.string() + " --output acc_x", 2,
              "frfkit estimate: " + log.string() +
                  ": --output: column 'acc_x' is not in the log (it has t, tau_m, acc_m, "
                  "pos_m, vel_m, pos_l)");
}

TEST_F(EstimateCli, FrfWithNonIncreasingFrequenciesIsRejected) {
  const auto frf = write("bad.csv", "# format: frfkit.frf/1\nfreq_hz,re,im\n1,1,0\n2,1,0\n2,1,0\n");
  expect_exit(
      "features " + frf.string(), 2,
      "frfkit features: " + frf.string() + ":5: freq_hz: frequencies do not increase (2 after 2)");
}

TEST_F(EstimateCli, BandAboveNyquistIsRejected) {
  const auto log = simulated_log();
  ASSERT_EQ(run("estimate " + log.string() + " -o " + path("frf.csv").string()), 0);
  expect_exit("features " + path("frf.csv").string() + " --band 1:600", 2,
              "frfkit features: --band: 1:600 Hz reaches the Nyquist frequency 500 Hz");
}

TEST_F(EstimateCli, FeaturesWithNoPairInBandExitsOneAndWritesNothing) {
  // A rigid body, G = 1/J: no resonance, no anti-resonance.
  std::string text = "# format: frfkit.frf/1\nfreq_hz,re,im,coherence\n";
  for (int i = 1; i <= 200; ++i) text += std::to_string(0.1 * i) + ",27.5,0,1\n";
  const auto frf = write("rigid.csv", text);
  std::string err;
  EXPECT_EQ(run("features " + frf.string() + " -o " + path("out.file").string(), &err), 1);
  EXPECT_EQ(err.rfind("frfkit features: no_pair_in_band: ", 0), 0U) << err;
  EXPECT_FALSE(fs::exists(path("out.file")));
}

TEST_F(EstimateCli, EstimateThenFeaturesFindsTheThesisPair) {
  // The experiment: a 60 s chirp at 40 dB output SNR, foh.
  const auto log = simulated_log("--noise-snr-db 40 --seed 5", "60");
  std::string out;
  ASSERT_EQ(run("estimate " + log.string() + " --estimator lpm -o " + path("frf.csv").string()), 0);
  const frf::Frf est = frf::read_frf(path("frf.csv").string());
  EXPECT_EQ(frf::find_meta(est.metadata, "hold"), "foh");
  ASSERT_EQ(run("features " + path("frf.csv").string() + " --band 0.2:20 -o " +
                    path("feat.json").string() + " --json",
                nullptr, &out),
            0);
  const auto feat = nlohmann::json::parse(slurp(path("feat.json")));
  ASSERT_EQ(feat["resonances"].size(), 1U);
  ASSERT_EQ(feat["anti_resonances"].size(), 1U);
  // MATH.md §2: ω_z = √(k_g/J_g), ω_p = √(k_g (J_m+J_g)/(J_m J_g)).
  const double wz = std::sqrt(5.0 / 0.03);
  const double wp = std::sqrt(5.0 * 0.036 / (0.006 * 0.03));
  EXPECT_NEAR(feat["anti_resonances"][0]["omega_rad_s"].get<double>(), wz, 0.005 * wz);
  EXPECT_NEAR(feat["resonances"][0]["omega_rad_s"].get<double>(), wp, 0.005 * wp);
  EXPECT_NEAR(feat["dc_gain"].get<double>(), 1.0 / 0.036, 0.01 / 0.036);
}

}  // namespace
