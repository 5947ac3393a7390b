// SPDX-License-Identifier: GPL-3.0-or-later
#include "match/servo.hpp"

#include <cmath>

#include "frf/error.hpp"

namespace match::ffw {
namespace {

void check_positive(double v, const char* name) {
  if (!(std::isfinite(v) && v > 0.0)) {
    throw frf::InputError("", 0, name, "must be positive and finite, got " + frf::format_double(v));
  }
}

}  // namespace

void ServoOptions::validate() const {
  check_positive(gains.k_p, "k_p");
  check_positive(gains.k_v, "k_v");
  check_positive(gains.T_i, "T_i");
  check_positive(sample_rate_hz, "sample_rate_hz");
}

Servo::Servo(const ServoOptions& options)
    : k_p_(options.gains.k_p),
      k_v_(options.gains.k_v),
      T_i_(options.gains.T_i),
      period_(options.period_s()) {
  options.validate();
}

}  // namespace match::ffw
