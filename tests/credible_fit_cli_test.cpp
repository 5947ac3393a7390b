// SPDX-License-Identifier: GPL-3.0-or-later
// A fit that runs off from its closed-form start is a reported numerical failure, never a model
// file: a logger-style speed log of the Appendix C k_g 32 plant at 30 dB where the features pair
// the wrong lines (2.19/3.89 Hz and 4.41/4.70 Hz against the true 2.3/4.6 Hz region), and the
// Ceres fit then sent J_g to 1.4e59 and k_l to 7.5e204 with a rank-deficient Jacobian, written
// with exit 0 before this test.
#include <filesystem>
#include <string>

#include <gtest/gtest.h>

#include "cli_fixture.hpp"

namespace {

class CredibleFitCli : public frfkit::test::CliTest {};

TEST_F(CredibleFitCli, AFitThatLeavesTheClosedFormsScaleIsExitOneAndNoFile) {
  const std::string plant = std::string(FRFKIT_DATASETS) + "/plants/thesis_appendix_c_kg32.json";
  const frfkit::test::CliRun sim =
      run("simulate --plant " + plant +
          " --sweep log --f0 0.2 --f1 40 --duration 90 --fs 1000 --amplitude 0.5 --noise-snr-db 30"
          " --seed 11 --no-metadata --columns t,tau_m,vel_m --rename t=time,tau_m=cur,vel_m=speed"
          " --scale tau_m=0.8 -o " +
          path("drive.csv").string());
  ASSERT_EQ(sim.status, 0) << sim.err;
  const frfkit::test::CliRun r =
      run("identify " + path("drive.csv").string() +
          " --model three_mass --time time --input cur --input-scale 0.8 --output speed"
          " --output-quantity velocity --band 0.3:35 --json -o " +
          path("m.json").string());
  EXPECT_EQ(r.status, 1) << r.err;
  EXPECT_FALSE(std::filesystem::exists(path("m.json")));
  EXPECT_NE(r.out.find("\"status\":\"diverged\""), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("the fit is not credible: J_g went from "), std::string::npos) << r.out;
}

}  // namespace
