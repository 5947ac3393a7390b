// SPDX-License-Identifier: GPL-3.0-or-later
// Every enumeration's names as docs/FORMATS.md spells them (the files' and flags' values): each
// value has its name, each name reads back to its value, and anything else reads as nothing.
#include <gtest/gtest.h>

#include <optional>
#include <string_view>
#include <utility>
#include <vector>

#include "frf/excitation.hpp"
#include "frf/features.hpp"
#include "frf/hold.hpp"
#include "frf/runner.hpp"
#include "frf/signal.hpp"
#include "frf/welch.hpp"
#include "match/closed_form.hpp"
#include "match/feedforward.hpp"
#include "match/fit.hpp"
#include "match/params.hpp"
#include "match/pipeline.hpp"
#include "match/validate.hpp"

namespace {

template <class E, class FromString>
void expect_names(const std::vector<std::pair<E, std::string_view>>& names, FromString parse) {
  for (const auto& [value, name] : names) {
    EXPECT_EQ(to_string(value), name);
    const std::optional<E> read = parse(name);
    ASSERT_TRUE(read.has_value()) << name;
    EXPECT_EQ(*read, value) << name;
  }
  for (const std::string_view other : {"", "?", "Zoh", " ok", "ok ", "unknown"}) {
    bool taken = false;
    for (const auto& entry : names) taken = taken || entry.second == other;
    if (!taken) {
      EXPECT_FALSE(parse(other).has_value()) << "'" << other << "'";
    }
  }
}

TEST(EnumNames, Libfrf) {
  using frf::Signal;
  expect_names<Signal>({{Signal::pos_m, "pos_m"},
                        {Signal::vel_m, "vel_m"},
                        {Signal::acc_m, "acc_m"},
                        {Signal::pos_l, "pos_l"}},
                       frf::signal_from_string);
  expect_names<frf::Hold>({{frf::Hold::zoh, "zoh"}, {frf::Hold::foh, "foh"}},
                          frf::hold_from_string);
  using Status = frf::Features::Status;
  expect_names<Status>({{Status::ok, "ok"}, {Status::no_pair_in_band, "no_pair_in_band"}},
                       frf::features_status_from_string);
  expect_names<frf::Injection>(
      {{frf::Injection::torque, "torque"}, {frf::Injection::reference, "reference"}},
      frf::injection_from_string);
  expect_names<frf::Sweep>({{frf::Sweep::linear, "linear"}, {frf::Sweep::log, "log"}},
                           frf::sweep_from_string);
  using frf::Window;
  expect_names<Window>({{Window::hann, "hann"},
                        {Window::hamming, "hamming"},
                        {Window::flattop, "flattop"},
                        {Window::rectangular, "rectangular"}},
                       frf::window_from_string);
  using frf::Detrend;
  expect_names<Detrend>(
      {{Detrend::none, "none"}, {Detrend::mean, "mean"}, {Detrend::linear, "linear"}},
      frf::detrend_from_string);
  using frf::Estimator;
  expect_names<Estimator>({{Estimator::h1, "h1"},
                           {Estimator::h2, "h2"},
                           {Estimator::hv, "hv"},
                           {Estimator::closed_loop, "closed_loop"}},
                          frf::estimator_from_string);
}

TEST(EnumNames, Libmatch) {
  using match::ffw::FeedforwardKind;
  expect_names<FeedforwardKind>({{FeedforwardKind::none, "none"},
                                 {FeedforwardKind::exact, "exact"},
                                 {FeedforwardKind::thesis, "thesis"}},
                                match::ffw::feedforward_kind_from_string);
  using match::MatchStatus;
  expect_names<MatchStatus>({{MatchStatus::ok, "ok"},
                             {MatchStatus::no_pair_in_band, "no_pair_in_band"},
                             {MatchStatus::not_interlacing, "not_interlacing"},
                             {MatchStatus::no_positive_solution, "no_positive_solution"},
                             {MatchStatus::diverged, "diverged"},
                             {MatchStatus::not_converged, "not_converged"}},
                            match::match_status_from_string);
  using match::Strategy;
  expect_names<Strategy>({{Strategy::lowest_pair, "lowest_pair"},
                          {Strategy::terminal_pair, "terminal_pair"},
                          {Strategy::highest_pair, "highest_pair"}},
                         match::strategy_from_string);
  expect_names<match::FitMethod>(
      {{match::FitMethod::ceres, "ceres"}, {match::FitMethod::nlopt, "nlopt"}},
      match::fit_method_from_string);
  using match::ffw::CompensationMode;
  expect_names<CompensationMode>({{CompensationMode::none, "none"},
                                  {CompensationMode::angle, "angle"},
                                  {CompensationMode::angle_speed, "angle_speed"}},
                                 match::ffw::compensation_mode_from_string);
  using match::ffw::ValidationStatus;
  expect_names<ValidationStatus>(
      {{ValidationStatus::ok, "ok"}, {ValidationStatus::unstable, "unstable"}},
      match::ffw::validation_status_from_string);
  using Method = match::MatchOptions::Method;
  expect_names<Method>({{Method::closed_form, "closed_form"},
                        {Method::appendix_e, "appendix_e"},
                        {Method::ceres, "ceres"},
                        {Method::nlopt, "nlopt"}},
                       match::match_method_from_string);
  using match::ModelType;
  expect_names<ModelType>(
      {{ModelType::two_mass, "two_mass"}, {ModelType::three_mass, "three_mass"}},
      match::model_type_from_string);
}

}  // namespace
