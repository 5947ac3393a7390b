// SPDX-License-Identifier: GPL-3.0-or-later
#include "frf/external_plant.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstddef>
#include <cstdio>
#include <numbers>
#include <span>
#include <stdexcept>
#include <string>
#include <vector>

#include "frf/chain.hpp"
#include "frf/error.hpp"
#include "frf/lti_plant.hpp"

namespace {

constexpr double kFs = 1000.0;
constexpr std::size_t kSamples = 3000;

// The test plant program (tests/test_plant_program.cpp), with one of its misbehaviour flags.
std::string plant_command(const std::string& flag = "") {
  std::string command = FRFKIT_TEST_PLANT;
  if (!flag.empty()) command += " " + flag;
  return command;
}

std::string file_of(const std::string& command) { return "plant command '" + command + "'"; }

// A linear chirp 0.1 → 20 Hz over 3 s, 0.5 N·m: tau(t) = 0.5 sin(2π (f0 t + (f1 − f0) t² / 2T)).
std::vector<double> chirp_torque() {
  constexpr double f0 = 0.1;
  constexpr double f1 = 20.0;
  constexpr double duration = static_cast<double>(kSamples) / kFs;
  std::vector<double> tau(kSamples);
  for (std::size_t k = 0; k < kSamples; ++k) {
    const double t = static_cast<double>(k) / kFs;
    tau[k] =
        0.5 * std::sin(2.0 * std::numbers::pi * (f0 * t + (f1 - f0) * t * t / (2.0 * duration)));
  }
  return tau;
}

struct Record {
  explicit Record(std::size_t n) : pos_m(n), vel_m(n), acc_m(n), pos_l(n) {}

  frf::OutputBlock block(std::size_t begin, std::size_t count) {
    return {.pos_m = std::span(pos_m).subspan(begin, count),
            .vel_m = std::span(vel_m).subspan(begin, count),
            .acc_m = std::span(acc_m).subspan(begin, count),
            .pos_l = std::span(pos_l).subspan(begin, count)};
  }

  std::vector<double> pos_m, vel_m, acc_m, pos_l;
};

// The same plant as the test program's, in process.
Record reference_record(const std::vector<double>& tau) {
  frf::LtiPlant plant(frf::decoupled_state_space(frf::two_mass_chain(
                          {.J_m = 6e-3, .J_g = 30e-3, .k_g = 5.0, .d_g = 30e-3})),
                      frf::kChainOutputs, {.sample_rate_hz = kFs, .hold = frf::Hold::zoh});
  Record run(tau.size());
  plant.step(tau, run.block(0, tau.size()));
  return run;
}

// A block with only some outputs wanted. (Designated initializers that leave out members of
// OutputBlock warn with -Wmissing-field-initializers on GCC 12.)
frf::OutputBlock acc_block(std::span<double> acc) {
  frf::OutputBlock out;
  out.acc_m = acc;
  return out;
}

void expect_same(const Record& got, const Record& want) {
  EXPECT_EQ(got.acc_m, want.acc_m);
  EXPECT_EQ(got.pos_m, want.pos_m);
  EXPECT_EQ(got.vel_m, want.vel_m);
  EXPECT_EQ(got.pos_l, want.pos_l);
}

// The what() of the frf::InputError that `f` throws.
template <class F>
std::string input_error(F&& f) {
  try {
    f();
  } catch (const frf::InputError& e) {
    return e.what();
  }
  return "no frf::InputError";
}

// What a whole chirp run of the test plant with `flag` throws.
std::string run_error(const std::string& flag, double timeout_s = 10.0) {
  return input_error([&] {
    frf::ExternalPlant plant(plant_command(flag), {.sample_rate_hz = kFs, .timeout_s = timeout_s});
    const std::vector<double> tau = chirp_torque();
    Record run(tau.size());
    plant.step(tau, run.block(0, tau.size()));
  });
}

TEST(ExternalPlant, NamesTheOutputsTheProgramAnnounces) {
  const frf::ExternalPlant plant(plant_command(), {.sample_rate_hz = kFs});
  const std::vector<frf::Signal> want = {frf::Signal::acc_m, frf::Signal::pos_m, frf::Signal::vel_m,
                                         frf::Signal::pos_l};
  EXPECT_EQ(plant.outputs(), want);
  EXPECT_EQ(plant.sample_rate_hz(), kFs);
  EXPECT_EQ(plant.command(), plant_command());
}

TEST(ExternalPlant, MatchesTheInProcessPlantBitForBitInOneBlock) {
  const std::vector<double> tau = chirp_torque();
  frf::ExternalPlant plant(plant_command(), {.sample_rate_hz = kFs});
  Record run(tau.size());
  plant.step(tau, run.block(0, tau.size()));
  expect_same(run, reference_record(tau));
}

TEST(ExternalPlant, MatchesTheInProcessPlantBitForBitInSeveralBlocks) {
  const std::vector<double> tau = chirp_torque();
  frf::ExternalPlant plant(plant_command(), {.sample_rate_hz = kFs});
  Record run(tau.size());
  std::size_t begin = 0;
  for (const std::size_t count : {1, 1, 2, 97, 1000, 1, 899}) {
    plant.step(std::span(tau).subspan(begin, count), run.block(begin, count));
    begin += count;
  }
  plant.step(std::span(tau).subspan(begin), run.block(begin, tau.size() - begin));
  expect_same(run, reference_record(tau));
}

TEST(ExternalPlant, ResetStartsTheSameRunAgain) {
  const std::vector<double> tau = chirp_torque();
  frf::ExternalPlant plant(plant_command(), {.sample_rate_hz = kFs});
  Record first(tau.size());
  plant.step(std::span(tau).first(1234), first.block(0, 1234));
  plant.reset();
  Record again(tau.size());
  plant.step(tau, again.block(0, tau.size()));
  expect_same(again, reference_record(tau));
}

TEST(ExternalPlant, WritesOnlyTheRequestedOutputs) {
  const std::vector<double> tau = chirp_torque();
  frf::ExternalPlant plant(plant_command(), {.sample_rate_hz = kFs});
  std::vector<double> acc(tau.size());
  plant.step(tau, acc_block(acc));
  EXPECT_EQ(acc, reference_record(tau).acc_m);
}

TEST(ExternalPlant, AskingForAnOutputThePlantDoesNotNameIsALogicError) {
  const std::vector<double> tau = chirp_torque();
  frf::ExternalPlant plant(plant_command("--acc-only"), {.sample_rate_hz = kFs});
  std::vector<double> acc(tau.size());
  std::vector<double> pos_l(tau.size());
  try {
    frf::OutputBlock out = acc_block(acc);
    out.pos_l = pos_l;
    plant.step(tau, out);
    ADD_FAILURE() << "no std::logic_error";
  } catch (const std::logic_error& e) {
    EXPECT_STREQ(e.what(),
                 "ExternalPlant::step: the plant does not provide pos_l (it names acc_m)");
  }
  plant.step(tau, acc_block(acc));  // the refused call sent nothing
  EXPECT_EQ(acc, reference_record(tau).acc_m);
}

TEST(ExternalPlant, OutputSpansOfAnotherSizeOrANonFiniteTorqueAreInvalidArguments) {
  frf::ExternalPlant plant(plant_command(), {.sample_rate_hz = kFs});
  std::vector<double> tau = {0.0, 0.5, 1.0};
  std::vector<double> acc(2);
  EXPECT_THROW(plant.step(tau, acc_block(acc)), std::invalid_argument);
  acc.resize(3);
  tau[1] = std::nan("");
  EXPECT_THROW(plant.step(tau, acc_block(acc)), std::invalid_argument);
}

TEST(ExternalPlant, OptionsOutOfRangeAreInvalidArguments) {
  try {
    const frf::ExternalPlant plant(plant_command(), {.sample_rate_hz = 0.0});
    ADD_FAILURE() << "no std::invalid_argument";
  } catch (const std::invalid_argument& e) {
    EXPECT_STREQ(e.what(),
                 "ExternalPlant: Options::sample_rate_hz must be positive and finite, got 0");
  }
  EXPECT_THROW(frf::ExternalPlant(plant_command(), {.timeout_s = std::nan("")}),
               std::invalid_argument);
}

TEST(ExternalPlant, AnswerWithTooFewFieldsNamesItsLine) {
  EXPECT_EQ(run_error("--bad-count"), file_of(plant_command("--bad-count")) +
                                          ":7: outputs: expected 4 fields, got 3: '1 2 3'");
}

TEST(ExternalPlant, AnswerThatIsNotANumberNamesTheOutput) {
  EXPECT_EQ(run_error("--bad-number"),
            file_of(plant_command("--bad-number")) + ":5: pos_m: 'abc' is not a number");
}

TEST(ExternalPlant, AnswerThatIsNotFiniteNamesTheOutput) {
  EXPECT_EQ(run_error("--not-finite"),
            file_of(plant_command("--not-finite")) + ":3: vel_m: 'nan' is not a finite number");
}

TEST(ExternalPlant, PlantThatExitsEarlyGivesItsExitStatus) {
  EXPECT_EQ(run_error("--exit-early"),
            file_of(plant_command("--exit-early")) +
                ":6: outputs: the plant exited before answering (exit status 3)");
}

TEST(ExternalPlant, PlantThatStopsAnsweringTimesOut) {
  // 3 s: long enough for the test plant to start and answer its first lines on a loaded
  // machine under the sanitizers (0.5 s was not), short enough to keep the suite quick.
  const auto start = std::chrono::steady_clock::now();
  EXPECT_EQ(run_error("--hang", 3.0),
            file_of(plant_command("--hang")) + ":4: outputs: no answer within 3 s");
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  EXPECT_GE(seconds, 3.0);
  EXPECT_LT(seconds, 15.0);
}

TEST(ExternalPlant, CommandThatDoesNotExistExitsBeforeNamingOutputs) {
  const std::string command = "/nonexistent/frfkit-plant";
  EXPECT_EQ(input_error([&] { const frf::ExternalPlant plant(command, {}); }),
            file_of(command) + ":1: outputs: the plant exited before answering (exit status 127)");
}

TEST(ExternalPlant, UnknownOutputNameIsAnError) {
  EXPECT_EQ(run_error("--bad-outputs"),
            file_of(plant_command("--bad-outputs")) +
                ":1: outputs: 'torque' is not a signal name (known: pos_m, vel_m, acc_m, pos_l)");
}

TEST(ExternalPlant, OutputNamedTwiceIsAnError) {
  EXPECT_EQ(run_error("--duplicate-outputs"),
            file_of(plant_command("--duplicate-outputs")) + ":1: outputs: 'acc_m' is named twice");
}

TEST(ExternalPlant, PlantThatNamesNoOutputsIsAnError) {
  EXPECT_EQ(input_error([] { const frf::ExternalPlant plant("echo", {}); }),
            "plant command 'echo':1: outputs: the plant named no outputs");
}

TEST(ExternalPlant, AnswerBeforeItsSampleWasSentIsAnError) {
  const std::vector<double> tau = chirp_torque();
  const Record want = reference_record(tau);
  const std::string command = plant_command("--extra-line");
  frf::ExternalPlant plant(command, {.sample_rate_hz = kFs});
  Record run(tau.size());
  plant.step(std::span(tau).first(1), run.block(0, 1));
  EXPECT_EQ(input_error([&] { plant.step(std::span(tau).subspan(1, 1), run.block(1, 1)); }),
            file_of(command) + ":3: outputs: an answer before sample 1 was sent: '" +
                frf::format_double(want.acc_m[0]) + " " + frf::format_double(want.pos_m[0]) + " " +
                frf::format_double(want.vel_m[0]) + " " + frf::format_double(want.pos_l[0]) + "'");
}

TEST(ExternalPlant, StepAfterAFailureIsALogicErrorUntilReset) {
  const std::vector<double> tau = chirp_torque();
  const std::string command = plant_command("--bad-count");
  frf::ExternalPlant plant(command, {.sample_rate_hz = kFs});
  Record run(tau.size());
  EXPECT_THROW(plant.step(tau, run.block(0, tau.size())), frf::InputError);
  try {
    plant.step(tau, run.block(0, tau.size()));
    ADD_FAILURE() << "no std::logic_error";
  } catch (const std::logic_error& e) {
    EXPECT_EQ(std::string(e.what()),
              "ExternalPlant::step: " + file_of(command) + " failed; reset() starts it again");
  }
  plant.reset();
  Record again(5);
  plant.step(std::span(tau).first(5), again.block(0, 5));  // the plant misbehaves at sample 5
  const Record want = reference_record(std::vector<double>(tau.begin(), tau.begin() + 5));
  expect_same(again, want);
}

TEST(ExternalPlant, RestartedPlantMustNameTheSameOutputs) {
  const std::string marker =
      testing::TempDir() + "frfkit_external_plant_" + std::to_string(::getpid());
  std::remove(marker.c_str());
  const std::string command = "if [ -e '" + marker + "' ]; then echo acc_m; else : > '" + marker +
                              "'; echo acc_m pos_m; fi; cat > /dev/null";
  frf::ExternalPlant plant(command, {});
  EXPECT_EQ(input_error([&] { plant.reset(); }),
            file_of(command) +
                ":1: outputs: the plant named 'acc_m' after reset(), 'acc_m pos_m' before");
  std::remove(marker.c_str());
}

TEST(ExternalPlant, DestructorStopsAPlantThatIgnoresItsInput) {
  const auto start = std::chrono::steady_clock::now();
  { const frf::ExternalPlant plant("echo acc_m; sleep 60", {}); }
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  EXPECT_LT(seconds, 10.0);
}

}  // namespace
