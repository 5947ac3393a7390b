// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once

#include <limits>
#include <string>
#include <vector>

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
  // The layout of the log written (frf::WriteLogOptions, docs/FORMATS.md §1 "Logger-style files").
  bool no_metadata = false;          // --no-metadata
  std::vector<std::string> columns;  // --columns t,tau_m,pos_m
  std::vector<std::string> rename;   // --rename tau_m=iq,pos_m=enc
  std::vector<std::string> scale;    // --scale tau_m=0.5 (SI per logged unit)
  int digits = 0;                    // --digits N (0: shortest round trip)
  std::string output;                // -o
};

/// Runs it; with `preview_rows` > 0 the human summary also shows the log's first rows.
Outcome simulate(const SimulateFlags& flags, std::size_t preview_rows = 0);

}  // namespace frfkit::cli
