// SPDX-License-Identifier: GPL-3.0-or-later
// Logs as real drives write them, made with frfkit's own runner: no metadata, an excitation
// band that is not stated, a band that reaches Nyquist, a position beside a filtered speed.
// Each test is one failure users met (the real-logs issue) and what frfkit gives now.
#include <filesystem>
#include <string>

#include <gtest/gtest.h>

#include "cli_fixture.hpp"
#include "frf/frf.hpp"
#include "frf/metadata.hpp"

namespace {

namespace fs = std::filesystem;
using frfkit::test::CliRun;

const std::string kPlant = std::string(FRFKIT_DATASETS) + "/plants/thesis_fig_2_7.json";

class RealLogsCli : public frfkit::test::CliTest {
 protected:
  // A 60 s 0.1–20 Hz chirp log of Fig 2.7 at 40 dB, with `extra` simulate flags.
  fs::path log(const std::string& name, const std::string& extra) const {
    const CliRun r = run("simulate --plant " + kPlant + " --noise-snr-db 40 --seed 5 " + extra +
                         " -o " + path(name).string());
    EXPECT_EQ(r.status, 0) << r.err;
    return path(name);
  }

  frf::Frf estimate(const fs::path& log_file, const std::string& flags) const {
    const CliRun r =
        run("estimate " + log_file.string() + " " + flags + " -o " + path("frf.csv").string());
    EXPECT_EQ(r.status, 0) << flags << "\n" << r.err;
    return frf::read_frf(path("frf.csv").string());
  }
};

// Was: LPM (the default of identify) stopped with "--f1: must be below the Nyquist frequency"
// and dft refused a log without excitation metadata; every estimator wrote lines to Nyquist.
// Now each finds the excited band in the input's spectrum and writes only its lines.
TEST_F(RealLogsCli, WithoutMetadataEveryEstimatorWritesTheExcitedBandOnly) {
  const fs::path no_meta = log("drive.csv", "--no-metadata --columns t,tau_m,acc_m");
  for (const std::string estimator : {"lpm", "dft", "h1"}) {
    const frf::Frf g = estimate(no_meta, "--estimator " + estimator);
    ASSERT_FALSE(g.freq_hz.empty()) << estimator;
    EXPECT_EQ(frf::find_meta(g.metadata, "excited_band_from").value_or(""), "input spectrum");
    // The chirp's fades spread its band by a few lines: measured 0.0167–20.42 Hz.
    EXPECT_GE(g.freq_hz.front(), 0.0166) << estimator;
    EXPECT_LE(g.freq_hz.back(), 20.5) << estimator;
    EXPECT_GE(g.freq_hz.back(), 19.9) << estimator;
  }
}

// A log whose metadata states a band up to Nyquist (a white-noise or multisine logger) is
// estimated on the lines below Nyquist, not refused for an --f1 nobody gave.
TEST_F(RealLogsCli, AStatedBandUpToNyquistIsClampedNotAnError) {
  const fs::path stated = log("stated.csv", "--fs 500 --duration 20");
  const std::string text = frfkit::test::slurp(stated);
  const std::size_t at = text.find("f1_hz=20 ");
  ASSERT_NE(at, std::string::npos);
  const fs::path nyquist =
      write("nyquist.csv", text.substr(0, at) + "f1_hz=250 " + text.substr(at + 9));
  const frf::Frf g = estimate(nyquist, "--estimator lpm");
  EXPECT_LT(g.freq_hz.back(), 250.0);
  EXPECT_EQ(frf::find_meta(g.metadata, "excited_band_from").value_or(""), "excitation metadata");
}

// Was: without --output, vel_m was preferred to pos_m, and a drive's speed is often filtered.
// Now the angle is taken (exact through (jω)²) and the FRF says so.
TEST_F(RealLogsCli, WithoutOutputTheAngleIsPreferredToTheSpeed) {
  const fs::path both = log("both.csv", "--columns t,tau_m,vel_m,pos_m");
  const frf::Frf g = estimate(both, "--estimator lpm");
  EXPECT_EQ(frf::find_meta(g.metadata, "measured_output").value_or(""), "pos_m");
}

}  // namespace
