// SPDX-License-Identifier: GPL-3.0-or-later
// End-to-end tests of `frfkit match` and `frfkit identify` (docs/FORMATS.md §4, §5; docs/MATH.md
// §8).
#include <cmath>
#include <complex>
#include <filesystem>
#include <map>
#include <numbers>
#include <string>
#include <variant>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "cli_fixture.hpp"
#include "frf/error.hpp"
#include "match/closed_form.hpp"
#include "match/inverse_model.hpp"
#include "match/sha256.hpp"

namespace {

namespace fs = std::filesystem;
using frfkit::test::slurp;
using Params = std::map<std::string, double>;

const Params kFig27 = {{"J_m", 0.006}, {"J_g", 0.030}, {"k_g", 5.0}, {"d_g", 0.030}};
const Params kFig210 = {{"J_m", 0.006}, {"J_g", 0.030}, {"J_l", 0.060}, {"k_g", 5.0},
                        {"k_l", 5.0},   {"d_g", 0.030}, {"d_l", 0.030}};

std::string plant(const std::string& name) {
  return std::string(FRFKIT_DATASETS) + "/plants/" + name + ".json";
}

class MatchCli : public frfkit::test::CliTest {
 protected:
  // The issue's experiment: a 60 s 0.1–20 Hz chirp at 40 dB output SNR.
  fs::path simulated_log(const std::string& plant_name, const std::string& hold,
                         int seed = 3) const {
    const fs::path log = path("log.csv");
    const frfkit::test::CliRun r =
        run("simulate --plant " + plant(plant_name) + " --duration 60 --f0 0.1 --f1 20 --hold " +
            hold + " --noise-snr-db 40 --seed " + std::to_string(seed) + " -o " + log.string());
    EXPECT_EQ(r.status, 0) << r.err;
    return log;
  }

  // The exact FRF of a plant file, 0.1–20 Hz.
  fs::path exact_frf(const std::string& plant_file) const {
    const fs::path frf = path("frf.csv");
    const frfkit::test::CliRun r =
        run("response --plant " + plant_file + " --f0 0.1 --f1 20 --points 800 -o " + frf.string());
    EXPECT_EQ(r.status, 0) << r.err;
    return frf;
  }

  // Runs `frfkit ARGS -o model.json --json`, expects success, returns the model file.
  nlohmann::json model_from(const std::string& args) const {
    const frfkit::test::CliRun r = run(args + " -o " + path("model.json").string() + " --json");
    EXPECT_EQ(r.status, 0) << args << "\n" << r.err << r.out;
    if (r.status != 0) return {};
    EXPECT_EQ(nlohmann::json::parse(r.out)["status"], "ok") << r.out;
    return nlohmann::json::parse(slurp(path("model.json")));
  }

  // Exit 1, the status in the JSON summary, a one-line reason on stderr, and no file.
  nlohmann::json expect_numerical_failure(const std::string& args,
                                          const std::string& status) const {
    const frfkit::test::CliRun r = run(args + " -o " + path("out.file").string() + " --json");
    EXPECT_EQ(r.status, 1) << args << "\n" << r.err;
    EXPECT_FALSE(fs::exists(path("out.file")));
    const auto summary = nlohmann::json::parse(r.out);
    EXPECT_EQ(summary["status"], status) << r.out;
    return summary;
  }

  // Writes G(j2πf) on 400 log-spaced lines 0.1–20 Hz as an FRF file with coherence 1.
  template <typename F>
  fs::path frf_file(const std::string& name, F&& G, int lines = 400) const {
    std::string text = "# format: frfkit.frf/1\nfreq_hz,re,im,coherence\n";
    for (int i = 0; i < lines; ++i) {
      const double f = 0.1 * std::pow(200.0, i / (lines - 1.0));
      const std::complex<double> g = G(std::complex<double>(0.0, 2.0 * std::numbers::pi * f));
      text += frf::format_double(f) + "," + frf::format_double(g.real()) + "," +
              frf::format_double(g.imag()) + ",1\n";
    }
    return write(name, text);
  }
};

void expect_parameters_within(const nlohmann::json& model, const Params& truth, double rel,
                              const std::string& what) {
  ASSERT_TRUE(model.contains("parameters")) << what;
  for (const auto& [name, value] : truth) {
    const double got = model["parameters"][name].get<double>();
    EXPECT_NEAR(got, value, rel * value) << what << ": " << name << " = " << got;
  }
}

// A collocated pair G = (1/J)(s²/ω_z² + 2ζ s/ω_z + 1)/(s²/ω_p² + 2ζ s/ω_p + 1).
std::complex<double> pair_frf(std::complex<double> s, double J, double wz, double wp,
                              double zeta = 0.05) {
  return (s * s / (wz * wz) + 2.0 * zeta * s / wz + 1.0) /
         (J * (s * s / (wp * wp) + 2.0 * zeta * s / wp + 1.0));
}

TEST_F(MatchCli, ClosedFormOfAnExactFrfGivesTheThesisTwoMassParameters) {
  const fs::path frf = exact_frf(plant("thesis_fig_2_7"));
  const auto model = model_from("match " + frf.string() + " --model two_mass --method closed_form");
  // docs/MATH.md §8: damped |s| differs from the undamped frequencies by O(d²).
  expect_parameters_within(model, kFig27, 1e-3, "closed form");
  EXPECT_EQ(model["fit"]["method"], "closed_form");
  EXPECT_EQ(model["fit"]["iterations"], 0);
  EXPECT_EQ(model["matched"]["strategy"], "lowest_pair");
  EXPECT_EQ(model["source"]["file"], frf.string());
  EXPECT_EQ(model["source"]["sha256"], match::sha256_file(frf.string()));
  EXPECT_EQ(model["generator"].get<std::string>().rfind("frfkit 0.", 0), 0U) << model;
  // The model reads back as an inverse model.
  const match::InverseModel back = match::read_inverse_model(path("model.json").string());
  EXPECT_EQ(std::get<match::TwoMassParams>(back).k_g, model["parameters"]["k_g"].get<double>());
}

TEST_F(MatchCli, AppendixE1ConvergesToTheClosedFormWhenTheLoadIsHeavier) {
  const fs::path frf = exact_frf(plant("thesis_fig_2_7"));
  const auto cf = model_from("match " + frf.string() + " --model two_mass --method closed_form");
  const auto e1 = model_from("match " + frf.string() + " --model two_mass --method appendix_e");
  EXPECT_EQ(e1["fit"]["method"], "appendix_e");
  EXPECT_GT(e1["fit"]["iterations"].get<int>(), 1);
  for (const char* k : {"J_m", "J_g", "k_g", "d_g"}) {
    const double want = cf["parameters"][k].get<double>();
    EXPECT_NEAR(e1["parameters"][k].get<double>(), want, 1e-9 * want) << k;
  }
}

TEST_F(MatchCli, AppendixE1DivergesWhenTheMotorIsHeavierAndWritesNothing) {
  const auto p = write("heavy_motor.json",
                       R"({"format": "frfkit.model/1", "model": "two_mass", "parameters": )"
                       R"({"J_m": 0.03, "J_g": 0.006, "k_g": 5.0, "d_g": 0.01}})");
  const fs::path frf = exact_frf(p.string());
  const auto s = expect_numerical_failure(
      "match " + frf.string() + " --model two_mass --method appendix_e", "diverged");
  EXPECT_NE(s["message"].get<std::string>().find("J_g > J_m"), std::string::npos) << s;
}

TEST_F(MatchCli, ThreeMassClosedFormOfAnExactFrfGivesTheThesisParameters) {
  const fs::path frf = exact_frf(plant("thesis_fig_2_10"));
  const auto model =
      model_from("match " + frf.string() + " --model three_mass --method closed_form");
  // The frequencies and inertias to O(d²); the dampings by the stiffness-proportional rule,
  // which the Fig 2.10 set (d = 0.006 k) satisfies.
  expect_parameters_within(model, kFig210, 2e-3, "closed form");
  EXPECT_EQ(model["matched"]["strategy"], "lowest_pairs");
  EXPECT_EQ(model["matched"]["anti_resonances_rad_s"].size(), 2U);
  EXPECT_EQ(model["matched"]["resonances_rad_s"].size(), 2U);
}

TEST_F(MatchCli, UnknownStrategyIsRejected) {
  const fs::path frf = exact_frf(plant("thesis_fig_2_7"));
  expect_failure("match " + frf.string() + " --model two_mass --strategy lowest", 2,
                 "frfkit match: --strategy: unknown strategy 'lowest' (expected lowest_pair, "
                 "terminal_pair or highest_pair)");
}

TEST_F(MatchCli, UnknownMethodIsRejected) {
  const fs::path frf = exact_frf(plant("thesis_fig_2_7"));
  expect_failure("match " + frf.string() + " --model two_mass --method lsq", 2,
                 "frfkit match: --method: unknown method 'lsq' (expected closed_form, "
                 "appendix_e, ceres or nlopt)");
}

TEST_F(MatchCli, PlantOnlyModelIsRejected) {
  const fs::path frf = exact_frf(plant("thesis_fig_2_7"));
  expect_failure("match " + frf.string() + " --model multi_mass", 2,
                 "frfkit match: --model: unknown inverse model 'multi_mass' (expected two_mass, "
                 "three_mass or auto)");
}

TEST_F(MatchCli, StrategyForAThreeMassModelIsRejected) {
  const fs::path frf = exact_frf(plant("thesis_fig_2_10"));
  expect_failure("match " + frf.string() + " --model three_mass --strategy highest_pair", 2,
                 "frfkit match: --strategy: applies to --model two_mass or auto only (three_mass "
                 "uses the two lowest pairs)");
}

TEST_F(MatchCli, ExtrasWithoutAFitAreRejected) {
  const fs::path frf = exact_frf(plant("thesis_fig_2_7"));
  expect_failure("match " + frf.string() + " --model two_mass --method closed_form --extras delay",
                 2, "frfkit match: --extras: needs --method ceres or nlopt");
  expect_failure("match " + frf.string() + " --model two_mass --extras backlash", 2,
                 "frfkit match: --extras: unknown extra 'backlash' (expected delay, friction or "
                 "both)");
}

TEST_F(MatchCli, NanInTheFrfIsRejectedWithItsLine) {
  const auto frf = write("nan.csv", "# format: frfkit.frf/1\nfreq_hz,re,im\n1,27,0\n2,nan,0\n");
  expect_failure("match " + frf.string() + " --model two_mass", 2,
                 "frfkit match: " + frf.string() + ":4: re: nan is not a finite number");
}

TEST_F(MatchCli, FrfWithTooFewLinesHasNoPair) {
  const auto frf = frf_file(
      "short.csv", [](std::complex<double> s) { return pair_frf(s, 0.036, 12.9, 31.6); }, 5);
  const auto s =
      expect_numerical_failure("match " + frf.string() + " --model two_mass", "no_pair_in_band");
  EXPECT_EQ(s["message"],
            "no anti-resonance/resonance pair in 0.1–20 Hz: only 5 of its 5 lines have "
            "coherence >= 0.5");
}

TEST_F(MatchCli, RigidBodyHasNoPairInBandAndWritesNothing) {
  const auto frf = frf_file("rigid.csv", [](std::complex<double>) { return 27.5; });
  const frfkit::test::CliRun r =
      run("match " + frf.string() + " --model two_mass -o " + path("out.file").string());
  EXPECT_EQ(r.status, 1);
  EXPECT_EQ(r.err.rfind("frfkit match: no_pair_in_band: ", 0), 0U) << r.err;
  EXPECT_EQ(r.err.substr(r.err.size() - 18), "; nothing written\n") << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  EXPECT_FALSE(fs::exists(path("out.file")));
}

TEST_F(MatchCli, OnePairAskedForThreeMassHasNoPairInBand) {
  const fs::path frf = exact_frf(plant("thesis_fig_2_7"));
  const auto s =
      expect_numerical_failure("match " + frf.string() + " --model three_mass", "no_pair_in_band");
  EXPECT_EQ(s["message"],
            "a three_mass match needs two anti-resonance/resonance pairs; the features hold 1");
}

TEST_F(MatchCli, ResonanceBelowTheAntiResonanceIsNotInterlacing) {
  const auto frf = frf_file("noncollocated.csv", [](std::complex<double> s) {
    return pair_frf(s, 0.036, 2.0 * std::numbers::pi * 5.0, 2.0 * std::numbers::pi * 2.0);
  });
  const auto s = expect_numerical_failure(
      "match " + frf.string() + " --model two_mass --method closed_form", "not_interlacing");
  EXPECT_NE(s["message"].get<std::string>().find("must lie below the resonance"), std::string::npos)
      << s;
}

// The issue's acceptance runs: identify (LPM, features, closed form, Ceres fit) on a simulated
// chirp; measured errors are 0.4 % or less on every parameter, dampings included.
TEST_F(MatchCli, IdentifyTwoMassFromAFohLogRecoversTheThesisPlant) {
  const fs::path log = simulated_log("thesis_fig_2_7", "foh");
  const frfkit::test::CliRun r = run("identify " + log.string() + " --model two_mass -o " +
                                     path("model.json").string() + " --json");
  ASSERT_EQ(r.status, 0) << r.err;
  const auto summary = nlohmann::json::parse(r.out);
  EXPECT_EQ(summary["estimator"], "lpm");
  EXPECT_EQ(summary["hold"], "foh");
  const auto model = nlohmann::json::parse(slurp(path("model.json")));
  expect_parameters_within(model, kFig27, 0.03, "two_mass foh");
  EXPECT_EQ(model["fit"]["method"], "ceres");
  EXPECT_EQ(model["fit"]["start"], "closed_form");
  EXPECT_EQ(model["fit"]["status"], "ok");
  for (const char* k : {"J_m", "J_g", "k_g", "d_g"}) {
    ASSERT_TRUE(model["std"].contains(k)) << k;
    EXPECT_GT(model["std"][k].get<double>(), 0.0) << k;
  }
  EXPECT_EQ(model["source"]["file"], log.string());
  EXPECT_EQ(model["source"]["sha256"], match::sha256_file(log.string()));
}

TEST_F(MatchCli, IdentifyTwoMassFromAZohLogRecoversTheThesisPlant) {
  const fs::path log = simulated_log("thesis_fig_2_7", "zoh");
  // The fit models the zoh (docs/MATH.md §6); the closed form alone reads d_g 40 % high here.
  expect_parameters_within(model_from("identify " + log.string() + " --model two_mass"), kFig27,
                           0.03, "two_mass zoh");
}

TEST_F(MatchCli, IdentifyThreeMassFromAFohLogRecoversTheThesisPlant) {
  const fs::path log = simulated_log("thesis_fig_2_10", "foh");
  const auto model = model_from("identify " + log.string() + " --model three_mass");
  expect_parameters_within(model, kFig210, 0.03, "three_mass foh");
  EXPECT_EQ(model["std"].size(), 7U);
}

TEST_F(MatchCli, IdentifyThreeMassFromAZohLogRecoversTheThesisPlant) {
  const fs::path log = simulated_log("thesis_fig_2_10", "zoh");
  expect_parameters_within(model_from("identify " + log.string() + " --model three_mass"), kFig210,
                           0.03, "three_mass zoh");
}

TEST_F(MatchCli, LowestPairOfTheThreeMassPlantIsItsClosedForm) {
  // docs/MATH.md §3 undamped frequencies of Fig 2.10: ω² are the roots of J_g J_l x² − (J_g k_l +
  // J_l k_g + J_l k_l) x + k_g k_l (zeros) and of J_m J_g J_l x² − (…) x + J_tot k_g k_l (poles).
  // Its dampings are stiffness-proportional (d = 0.006 k), so the damped |s| equal them and
  // ζ = 0.006 ω/2.
  const double Jm = 0.006, Jg = 0.030, Jl = 0.060, kg = 5.0, kl = 5.0, Jt = Jm + Jg + Jl;
  auto lower_root = [](double a, double b, double c) {
    return (-b - std::sqrt(b * b - 4.0 * a * c)) / (2.0 * a);
  };
  const double wz = std::sqrt(lower_root(Jg * Jl, -(Jg * kl + Jl * kg + Jl * kl), kg * kl));
  const double wp = std::sqrt(lower_root(
      Jm * Jg * Jl, -(Jg * Jl * kg + Jm * Jg * kl + Jm * Jl * kg + Jm * Jl * kl), Jt * kg * kl));
  const match::TwoMassMatch want = match::closed_form_two_mass({1.0 / Jt, wz, wp, 0.003 * wz});
  ASSERT_EQ(want.status, match::MatchStatus::ok);
  const fs::path log = simulated_log("thesis_fig_2_10", "foh");
  const auto model = model_from("identify " + log.string() +
                                " --model two_mass --strategy lowest_pair --method closed_form");
  expect_parameters_within(
      model, {{"J_m", want.params.J_m}, {"J_g", want.params.J_g}, {"k_g", want.params.k_g}}, 0.03,
      "lowest pair");
  // ζ of the lowest anti-resonance is the least certain number: 4 of its 5 lines have low
  // coherence (measured 6 % high).
  expect_parameters_within(model, {{"d_g", want.params.d_g}}, 0.10, "lowest pair");
  EXPECT_EQ(model["matched"]["strategy"], "lowest_pair");
  EXPECT_NEAR(model["matched"]["anti_resonances_rad_s"][0].get<double>(), wz, 0.01 * wz);
  EXPECT_NEAR(model["matched"]["resonances_rad_s"][0].get<double>(), wp, 0.01 * wp);
}

TEST_F(MatchCli, ModelGoesToStdoutWithDashButNotWithJson) {
  const fs::path frf = exact_frf(plant("thesis_fig_2_7"));
  const frfkit::test::CliRun r =
      run("match " + frf.string() + " --model two_mass --method closed_form -o -");
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(nlohmann::json::parse(r.out)["format"], "frfkit.model/1");
  const frfkit::test::CliRun j = run("match " + frf.string() + " --model two_mass -o - --json");
  EXPECT_EQ(j.status, 2);
  EXPECT_EQ(j.err, "frfkit match: --json: cannot be used with -o -\n");
}

}  // namespace
