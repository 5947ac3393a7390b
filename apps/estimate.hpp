// SPDX-License-Identifier: GPL-3.0-or-later
// The FRF estimation `estimate` and `identify` share (docs/FORMATS.md §1, §2, §5; docs/MATH.md §6).
#pragma once

#include <cstddef>
#include <optional>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "frf/frf.hpp"
#include "frf/time_log.hpp"
#include "log_view.hpp"

namespace frfkit::cli {

/// The estimation flags of `frfkit estimate` (all but LOG and -o).
struct EstimateFlags {
  std::string estimator =
      "auto";             // or h1, h2, hv, dft, lpm, closed_loop, lpm_closed_loop, periodic
  std::string reference;  // the reference column; default ref when the log has it
  std::size_t period_samples = 0;  // 0: the metadata's period, else detect_period's
  std::optional<std::size_t> skip_periods;
  std::size_t segment_samples = 0;
  double overlap = 0.5;
  std::string window = "hann";
  std::string detrend = "mean";
  std::string input = "tau_m";
  std::string output;           // default acc_m, else pos_m, else vel_m
  std::string output_quantity;  // acceleration, velocity, position; default from the output's name
  std::string output_side;      // motor or link; default from the output's name
  double input_scale = 1.0;     // N·m per logged unit (--input-scale, --torque-constant)
  std::string input_unit;       // the logged input's unit, e.g. A (--input-unit)
  double output_scale = 1.0;
  std::string time;  // the time column; default t
  std::optional<double> sample_rate_hz;
  bool resample = false;
  std::string lpm_poles = "auto";  // or none (docs/MATH.md §6.6)
};

/// Registers --estimator … --resample on `app`, filling `flags` (its values are the defaults).
void add_estimate_options(CLI::App& app, EstimateFlags& flags);

/// An FRF estimated from logs, with what the summaries report.
struct EstimatedFrf {
  frf::Frf frf;             ///< acceleration over torque, metadata input/output/sample_rate_hz/hold
  std::string estimator;    ///< the estimator used (what auto chose)
  std::string output_name;  ///< the output column used
  bool converted = false;   ///< a velocity or position converted to the acceleration
  double sample_rate_hz = 0.0;
  std::string hold;
  std::string notes;  ///< extra summary lines (resampling), each "  …\n"
};

/// Reads the logs (records of one experiment) and estimates their FRF as `frfkit estimate`
/// does. Throws frf::InputError naming the log or the flag.
EstimatedFrf estimate_frf(const std::vector<std::string>& logs, const EstimateFlags& flags);

/// estimate_frf of logs already in memory, each named for the messages by `names`. Copies no
/// column unless a scale or the output's quantity needs a new one. Throws as the other does
/// (InputError for columns of different lengths too); std::invalid_argument unless there is one
/// name per log and at least one log.
EstimatedFrf estimate_frf(const std::vector<LogView>& logs, const std::vector<std::string>& names,
                          const EstimateFlags& flags);

}  // namespace frfkit::cli
