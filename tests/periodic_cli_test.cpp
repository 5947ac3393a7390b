// SPDX-License-Identifier: GPL-3.0-or-later
// Periodic excitation end to end (docs/MATH.md §6.3): a multisine or a sweep played several
// times, logged without metadata as a drive would, is recognised, estimated per period on its
// excited lines only, and identified with `identify`'s defaults.
#include <cmath>
#include <filesystem>
#include <map>
#include <string>

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "cli_fixture.hpp"
#include "frf/frf.hpp"
#include "frf/metadata.hpp"

namespace {

namespace fs = std::filesystem;
using frfkit::test::CliRun;

const std::string kPlant = std::string(FRFKIT_DATASETS) + "/plants/thesis_fig_2_7.json";
// Its parameters (datasets/plants/thesis_fig_2_7.json).
const std::map<std::string, double> kTruth = {
    {"J_m", 0.006}, {"J_g", 0.030}, {"k_g", 5.0}, {"d_g", 0.030}};
// An odd multisine, 0.5–30 Hz, 10 s periods (lines 0.1 Hz apart).
const std::string kOddMultisine =
    "--excitation multisine --odd-lines --f0 0.5 --f1 30 --duration 10 --periods 5 --seed 3 ";

class PeriodicCli : public frfkit::test::CliTest {
 protected:
  fs::path log(const std::string& name, const std::string& flags) const {
    const CliRun r = run("simulate --plant " + kPlant + " " + flags + " -o " + path(name).string());
    EXPECT_EQ(r.status, 0) << r.err;
    return path(name);
  }

  // The worst relative parameter error of `identify --model two_mass` with its defaults.
  double worst_identified_error(const fs::path& log_file, const std::string& flags = "") const {
    const CliRun r = run("identify " + log_file.string() + " --model two_mass " + flags + " -o " +
                         path("m.json").string());
    EXPECT_EQ(r.status, 0) << r.out << r.err;
    EXPECT_NE(r.err.find("estimated by periodic"), std::string::npos) << r.err;
    const auto model = nlohmann::json::parse(frfkit::test::slurp(path("m.json")));
    double worst = 0.0;
    for (const auto& [name, truth] : kTruth) {
      const double value = model["parameters"][name].get<double>();
      worst = std::max(worst, std::abs(value / truth - 1.0));
    }
    return worst;
  }
};

// Was: a multisine was estimated as one record, and dft wrote coherence 1 on its empty lines.
// Now `auto` finds the period in the input (no metadata) and writes the excited lines only: the
// odd multiples of 0.1 Hz, each with the std and coherence of the spread between periods.
TEST_F(PeriodicCli, AnOddMultisineWithoutMetadataIsEstimatedPerPeriodOnItsOddLines) {
  const fs::path ms = log("ms.csv", kOddMultisine + "--noise-snr-db 40 --no-metadata");
  const frf::Frf g = estimate(ms, "");
  EXPECT_EQ(frf::find_meta(g.metadata, "estimator"), "periodic");
  EXPECT_EQ(frf::find_meta(g.metadata, "period_from"), "input");
  EXPECT_EQ(frf::find_meta(g.metadata, "period_samples"), "10000");
  EXPECT_EQ(frf::find_meta(g.metadata, "periods"), "4");
  ASSERT_EQ(g.freq_hz.size(), 148U);  // bins 5, 7, … 299
  for (std::size_t i = 0; i < g.freq_hz.size(); ++i) {
    const double bin = g.freq_hz[i] / 0.1;
    EXPECT_NEAR(bin, 5.0 + 2.0 * static_cast<double>(i), 1e-9);
    EXPECT_GT(g.std_re[i], 0.0);
    EXPECT_LT(g.coherence[i], 1.0);
  }
  // Measured: J_m −0.03 %, J_g +0.54 %, k_g +0.05 %, d_g +0.66 %.
  EXPECT_LT(worst_identified_error(ms), 0.008);
}

// Was: dft wrote every line of the band, a multisine's empty ones included. Now it writes the
// lines its input excites: one period of the odd multisine gives its 148 odd lines.
TEST_F(PeriodicCli, TheDftOfOneMultisinePeriodKeepsItsExcitedLinesOnly) {
  const fs::path one = log("one.csv",
                           "--excitation multisine --odd-lines --f0 0.5 --f1 30 --duration 10 "
                           "--noise-snr-db 40 --no-metadata");
  const frf::Frf g = estimate(one, "--estimator dft");
  ASSERT_EQ(g.freq_hz.size(), 148U);
  for (std::size_t i = 0; i < g.freq_hz.size(); ++i) {
    EXPECT_NEAR(g.freq_hz[i] / 0.1, 5.0 + 2.0 * static_cast<double>(i), 1e-9);
  }
}

TEST_F(PeriodicCli, ThePeriodTheMetadataStatesIsTaken) {
  const frf::Frf g = estimate(log("ms.csv", kOddMultisine + "--noise-snr-db 40"), "");
  EXPECT_EQ(frf::find_meta(g.metadata, "estimator"), "periodic");
  EXPECT_EQ(frf::find_meta(g.metadata, "period_from"), "excitation metadata");
}

// In closed loop the per-period estimate needs no reference: the noise fed back does not repeat.
// A servo running, torque injected, 40 dB on input and output: measured J_m −0.02 %,
// J_g −0.21 %, k_g −0.07 %, d_g +0.11 %.
TEST_F(PeriodicCli, InClosedLoopThePeriodicEstimateIsUnbiased) {
  const fs::path cl = log("cl.csv",
                          "--excitation multisine --f0 0.5 --f1 30 --duration 10 --periods 5 "
                          "--closed-loop --inject torque --noise-snr-db 40 --input-noise-snr-db 40 "
                          "--seed 4 --no-metadata");
  EXPECT_LT(worst_identified_error(cl), 0.003);
  // The period is read from the reference, the excitation itself.
  EXPECT_EQ(frf::find_meta(estimate(cl, "").metadata, "period_from"), "reference");
}

// Repeated log sweeps, an encoder's angle the only output: measured J_m +0.70 %, J_g +0.20 %,
// k_g +0.63 %, d_g −1.42 %.
TEST_F(PeriodicCli, RepeatedSweepsOfAnEncoderAngleAreIdentified) {
  const fs::path sweeps =
      log("sweeps.csv",
          "--sweep log --f0 0.5 --f1 30 --duration 20 --periods 4 "
          "--encoder-counts 20000 --no-metadata --columns t,tau_m,pos_m --seed 3");
  EXPECT_LT(worst_identified_error(sweeps), 0.017);
}

TEST_F(PeriodicCli, TheEstimatorFlagsSayWhatTheyNeed) {
  const fs::path chirp = log("chirp.csv", "--noise-snr-db 40 --no-metadata --duration 20");
  CliRun r =
      run("estimate " + chirp.string() + " --estimator periodic -o " + path("g.csv").string());
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("the excitation repeats no period (give --period-samples)"),
            std::string::npos)
      << r.err;
  r = run("estimate " + chirp.string() + " --estimator lpm --period-samples 1000 -o " +
          path("g.csv").string());
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("--period-samples: needs --estimator periodic or auto, got lpm"),
            std::string::npos)
      << r.err;
  EXPECT_FALSE(fs::exists(path("g.csv")));
  // A Welch segment length asks for Welch: auto then takes h1.
  EXPECT_EQ(frf::find_meta(estimate(chirp, "--segment-samples 4096").metadata, "estimator"), "h1");
}

// A closed-loop log whose reference column has another name: --reference names it.
TEST_F(PeriodicCli, TheReferenceColumnCanHaveAnyName) {
  const fs::path cl = log("cl.csv",
                          "--closed-loop --noise-snr-db 40 --duration 30 --no-metadata "
                          "--rename ref=r_cmd");
  EXPECT_EQ(frf::find_meta(estimate(cl, "").metadata, "estimator"), "lpm");
  EXPECT_EQ(frf::find_meta(estimate(cl, "--reference r_cmd").metadata, "estimator"),
            "lpm_closed_loop");
  const CliRun r =
      run("estimate " + cl.string() + " --reference nope -o " + path("g.csv").string());
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("--reference: column 'nope' is not in the log"), std::string::npos) << r.err;
}

}  // namespace
