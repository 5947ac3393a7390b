// SPDX-License-Identifier: GPL-3.0-or-later
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include "common/text.hpp"
#include "frf/error.hpp"
#include "frf/runner.hpp"

namespace frf {
namespace {

/// A number of dB, +inf meaning none: NaN and −inf are not.
void check_db(double db, const char* flag) {
  if (std::isnan(db) || db == -std::numeric_limits<double>::infinity()) {
    fail(flag, "must be a number of dB");
  }
}

void check_counts(long counts, const char* flag) {
  if (counts < 0) fail(flag, "must not be negative, got " + std::to_string(counts));
}

}  // namespace

void RunOptions::validate() const {
  if (closed_loop) {
    if (!(servo_kp > 0.0) || !std::isfinite(servo_kp)) {
      fail("--servo-kp", "must be positive in closed loop, got " + format_double(servo_kp));
    }
    if (!(servo_kd >= 0.0) || !std::isfinite(servo_kd)) {
      fail("--servo-kd", "must not be negative, got " + format_double(servo_kd));
    }
  }
  check_db(output_snr_db, "--noise-snr-db");
  check_db(input_snr_db, "--input-noise-snr-db");
  check_db(process_snr_db, "--process-noise-snr-db");
  check_counts(encoder_counts, "--encoder-counts");
  check_counts(link_encoder_counts, "--link-encoder-counts");
  if (!std::isfinite(velocity_filter_hz) || velocity_filter_hz < 0.0) {
    fail("--velocity-filter-hz",
         "must be positive (or 0: none), got " + format_double(velocity_filter_hz));
  }
  if (voltage_drive) {
    voltage_drive->validate();
    if (closed_loop) {
      fail("--voltage-drive", "is open loop only (the servo commands torque), drop --closed-loop");
    }
  }
  if (block_samples == 0) throw std::invalid_argument("RunOptions: block_samples must be > 0");
}

}  // namespace frf
