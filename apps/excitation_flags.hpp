// SPDX-License-Identifier: GPL-3.0-or-later
// The excitation flags `simulate` and `excite` share (docs/FORMATS.md §5).
#pragma once

#include <string>
#include <vector>

#include <CLI/CLI.hpp>

namespace frfkit::cli {

struct ExcitationFlags {
  std::string kind = "chirp";    // --excitation chirp|multisine
  std::string sweep = "linear";  // --sweep linear|log
  double f0_hz = 0.1;
  double f1_hz = 20.0;
  double duration_s = 60.0;
  double sample_rate_hz = 1000.0;
  double amplitude = 0.5;
  double fade_s = 1.0;
  bool odd_lines = false;  // --odd-lines: a multisine on the odd bins only
  int periods = 1;         // --periods P: the signal played P times in a row
  std::string file;        // --excitation-file LOG.csv: play back its tau_m at its own rate
};

struct Excitation {
  std::vector<double> samples;  // at t_k = k / fs
  std::string description;      // the log's `excitation` metadata
  double sample_rate_hz = 0.0;  // [Hz]
};

void add_excitation_flags(CLI::App& app, ExcitationFlags& flags);

/// The excitation the flags ask for; throws frf::InputError naming the flag that breaks a rule,
/// or the file, line and column of a bad excitation file (docs/FORMATS.md §1).
Excitation make_excitation(const ExcitationFlags& flags);

}  // namespace frfkit::cli
