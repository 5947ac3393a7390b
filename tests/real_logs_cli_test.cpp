// SPDX-License-Identifier: GPL-3.0-or-later
// Logs as real drives write them, made with frfkit's own runner: no metadata, an excitation
// band that is not stated, a band that reaches Nyquist, a position beside a filtered speed.
// Each test is one failure users met (the real-logs issue) and what frfkit gives now.
#include <complex>
#include <filesystem>
#include <string>
#include <utility>
#include <vector>

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "cli_fixture.hpp"
#include "frf/frf.hpp"
#include "frf/hold.hpp"
#include "frf/metadata.hpp"
#include "frf/model_file.hpp"
#include "frf_error.hpp"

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

// Was: --output pos_l was fitted as a motor-side FRF without a word (J_m 1.5, k_g 21 238,
// exit 0). Now a link-side output is converted like a motor-side one and written as acc_l with
// output_side link, and a motor-side inverse model refuses it.
TEST_F(RealLogsCli, ALinkSideOutputIsConvertedAndRefusedByTheInverseModels) {
  const std::string plant = std::string(FRFKIT_DATASETS) + "/plants/thesis_fig_2_10.json";
  ASSERT_EQ(run("simulate --plant " + plant + " --noise-snr-db 40 --seed 3 -o " +
                path("all.csv").string())
                .status,
            0);
  const frf::Frf g = estimate(path("all.csv"), "--output pos_l");
  EXPECT_EQ(frf::find_meta(g.metadata, "output").value_or(""), "acc_l");
  EXPECT_EQ(frf::find_meta(g.metadata, "output_side").value_or(""), "link");
  EXPECT_EQ(frf::find_meta(g.metadata, "measured_output").value_or(""), "pos_l");
  expect_failure("identify " + path("all.csv").string() + " --output pos_l --model two_mass", 2,
                 "frfkit identify: frf: the FRF is of acc_l, not acc_m: a two_mass or three_mass "
                 "inverse model is matched to the motor-side FRF tau_m -> acc_m (docs/MATH.md "
                 "§2, §3); estimate it from a motor-side output");
}

// Was: an input in amperes or volts was printed as N·m, and nothing recorded a torque
// constant. Now the FRF records the input's unit and any constant, the summary says when the
// units are not SI, and the model file keeps the FRF's unit.
TEST_F(RealLogsCli, TheInputsUnitAndTorqueConstantAreRecorded) {
  const fs::path amps =
      log("amps.csv", "--no-metadata --columns t,tau_m,acc_m --rename tau_m=iq --scale tau_m=2");
  const frf::Frf per_amp = estimate(amps, "--input iq --input-unit A");
  EXPECT_EQ(frf::find_meta(per_amp.metadata, "frf_unit").value_or(""), "(rad/s²)/A");
  EXPECT_FALSE(frf::find_meta(per_amp.metadata, "torque_constant").has_value());
  const frf::Frf si = estimate(amps, "--input iq --input-unit A --torque-constant 0.5");
  EXPECT_EQ(frf::find_meta(si.metadata, "frf_unit").value_or(""), "(rad/s²)/(N·m)");
  EXPECT_EQ(frf::find_meta(si.metadata, "torque_constant").value_or(""), "0.5");
  EXPECT_EQ(frf::find_meta(si.metadata, "input_unit").value_or(""), "A");
  // The same plant per ampere: the response is the torque constant times the SI one.
  ASSERT_EQ(per_amp.G.size(), si.G.size());
  EXPECT_NEAR(std::abs(per_amp.G[100] / si.G[100]), 0.5, 1e-12);
  const CliRun r = run("identify " + amps.string() +
                       " --input iq --input-unit A --model two_mass -o " + path("m.json").string());
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NE((r.out + r.err).find("  units (rad/s²)/A: no torque constant given"), std::string::npos)
      << r.out << r.err;
  EXPECT_EQ(nlohmann::json::parse(frfkit::test::slurp(path("m.json")))["source"]["frf_unit"],
            "(rad/s²)/A");
}

// A position-only log with white noise at 35 dB of the angle's rms, under a log chirp 0.5–60 Hz,
// no metadata (Appendix B, k_g 32). The angle is estimated through its second difference
// (docs/MATH.md §6.5), where this noise is blue and fills the record's first sample, so the LPM
// does not pad the record as one at rest and its lowest lines (0.24–0.5 Hz, below the sweep's
// start) come out up to 24 times too large with a small std. Weighted by that std
// (docs/MATH.md §8), the fit runs off to J_m ≈ 1e-45 and is `diverged` (more than 1000× from
// its closed-form start); with the coherence weights it stopped at rms log error 0.99 against
// the estimate's noise 0.48 and the sanity gate gave poor_fit (docs/MATH.md §8.3). Since the
// features' count search runs on fewer lines (docs/MATH.md §7.5), every pair count's fit on
// this log is rejected before the match (an anti-resonance at 0.44 Hz with ζ 1.39):
// no_pair_in_band. Any way, identify writes nothing and exits 1. (With the angle estimated
// directly, as before the second difference, a model 4.6 % off was written; an encoder's angle,
// whose noise is its quantisation, now gives parameters within 0.1 %, RealisticLogs.)
TEST_F(RealLogsCli, ANoisyPositionLogIsRefusedNotWrittenAsAWrongModel) {
  const std::string plant = std::string(FRFKIT_DATASETS) + "/plants/thesis_appendix_b_kg32.json";
  ASSERT_EQ(run("simulate --plant " + plant +
                " --sweep log --f0 0.5 --f1 60 --duration 90 --noise-snr-db 35 --seed 99"
                " --no-metadata --columns t,tau_m,pos_m -o " +
                path("pos.csv").string())
                .status,
            0);
  const CliRun r = run("identify " + path("pos.csv").string() + " --model two_mass -o " +
                       path("m.json").string());
  EXPECT_EQ(r.status, 1) << r.err;
  EXPECT_NE(r.err.find("frfkit identify: no_pair_in_band: "), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("every fit was rejected as spurious"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(path("m.json")));
}

// Was: identify ignored a log's ref column (open-loop LPM, biased by the feedback); with
// --estimator closed_loop it fitted to Nyquist and the parameters came out 4–10 % off. Now the
// default estimator is LPM of the closed loop, on the thesis plants at 40 dB under a PD servo
// with the chirp injected at the reference (as datasets/ makes its closed-loop log).
TEST_F(RealLogsCli, ClosedLoopLogsAreEstimatedAndIdentifiedByDefault) {
  struct Case {
    std::string plant, model;
  };
  for (const Case& c :
       {Case{"thesis_fig_2_7", "two_mass"}, Case{"thesis_fig_2_10", "three_mass"}}) {
    const std::string plant_file = std::string(FRFKIT_DATASETS) + "/plants/" + c.plant + ".json";
    const CliRun sim = run("simulate --plant " + plant_file +
                           " --closed-loop --inject reference --amplitude 0.02 --noise-snr-db 40"
                           " --seed 121 --columns t,tau_m,acc_m,pos_m,ref -o " +
                           path("cl.csv").string());
    ASSERT_EQ(sim.status, 0) << sim.err;
    const frf::Frf g = estimate(path("cl.csv"), "");
    EXPECT_EQ(frf::find_meta(g.metadata, "estimator").value_or(""), "lpm_closed_loop");
    const frf::PlantModel truth = frf::read_plant_model(plant_file);
    // Measured 0.093 % (Fig 2.7) and 0.103 % (Fig 2.10); the target is 1 %.
    EXPECT_LT(frfkit::test::median_error(g, truth.chain, frf::Hold::zoh, 1000.0, 0.2, 20.0), 0.002)
        << c.plant;
    const CliRun id = run("identify " + path("cl.csv").string() + " --model " + c.model +
                          " --json -o " + path("m.json").string());
    ASSERT_EQ(id.status, 0) << id.err << id.out;
    const auto model = nlohmann::json::parse(frfkit::test::slurp(path("m.json")));
    const auto params = nlohmann::json::parse(frfkit::test::slurp(plant_file))["parameters"];
    for (const auto& [name, value] : params.items()) {
      if (name.starts_with("d_")) continue;  // the zoh's apparent damping (docs/MATH.md §6)
      const double want = value.get<double>();
      // Measured: at most 0.16 % (J_l); the target is 3 %.
      EXPECT_NEAR(model["parameters"][name].get<double>(), want, 0.005 * want) << c.plant << name;
    }
  }
}

}  // namespace
