// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once

#include <limits>
#include <string>

#include "cli.hpp"
#include "excitation_flags.hpp"

namespace frfkit::cli {

/// `frfkit simulate`: a chirp runner on a model or external plant (docs/FORMATS.md §5).
struct SimulateFlags {
  std::string plant;          // --plant P.json
  std::string plant_command;  // --plant-command CMD
  double plant_timeout_s = 10.0;
  ExcitationFlags excitation;
  std::string hold = "zoh";
  double noise_snr_db = std::numeric_limits<double>::infinity();
  double input_noise_snr_db = std::numeric_limits<double>::infinity();
  std::uint64_t seed = 1;
  long encoder_counts = 0;
  bool closed_loop = false;
  std::string inject = "torque";
  double servo_bandwidth_hz = 1.0;
  double servo_kp = 0.0;  // 0: from --servo-bandwidth and the plant's total inertia
  double servo_kd = -1.0;
  std::string output;  // -o
};

/// Runs it; with `preview_rows` > 0 the human summary also shows the log's first rows.
Outcome simulate(const SimulateFlags& flags, std::size_t preview_rows = 0);

}  // namespace frfkit::cli
