// SPDX-License-Identifier: GPL-3.0-or-later
#include "frf/drive.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

#include "common/text.hpp"
#include "frf/error.hpp"

namespace frf {

void VoltageDrive::validate() const {
  const auto positive = [](const char* name, double v) {
    if (!std::isfinite(v) || !(v > 0.0)) {
      fail("--voltage-drive", std::string(name) + " must be positive, got " + format_double(v));
    }
  };
  positive("R", resistance_ohm);
  positive("L", inductance_h);
  positive("K", motor_constant);
}

VoltageDriveModel::VoltageDriveModel(const VoltageDrive& drive, double sample_rate_hz)
    : drive_(drive) {
  drive.validate();
  if (!std::isfinite(sample_rate_hz) || !(sample_rate_hz > 0.0)) {
    throw std::invalid_argument("VoltageDriveModel: sample rate must be finite and positive");
  }
  // docs/MATH.md §6.4: h = T R/L, a = e^{−h}; the weights of u and of ω linear over the sample.
  const double R = drive.resistance_ohm;
  const double h = drive.resistance_ohm / (drive.inductance_h * sample_rate_hz);
  a_ = std::exp(-h);
  const double one_minus_a = -std::expm1(-h);
  b_ = one_minus_a / R;
  // (1/τ)∫_0^T e^{−(T−σ)/τ} σ/T dσ = (1 − a) − ((1 − a) − h a)/h
  const double ramp = one_minus_a - (one_minus_a - h * a_) / h;
  const double k_over_r = drive.motor_constant / R;
  c0_ = k_over_r * (one_minus_a - ramp);
  c1_ = k_over_r * ramp;
}

void VoltageDriveModel::advance(double voltage, double omega) {
  const double omega_next = 2.0 * omega - omega_prev_;  // linear extrapolation, docs/MATH.md §6.4
  i_ = a_ * i_ + b_ * voltage - c0_ * omega - c1_ * omega_next;
  omega_prev_ = omega;
}

void VoltageDriveModel::reset() {
  i_ = 0.0;
  omega_prev_ = 0.0;
}

}  // namespace frf
