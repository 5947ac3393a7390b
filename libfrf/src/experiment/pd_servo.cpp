// SPDX-License-Identifier: GPL-3.0-or-later
#include "frf/pd_servo.hpp"

#include <cmath>
#include <numbers>

#include "frf/error.hpp"

namespace frf {

PdGains pd_servo_gains(const PdServoRequest& request) {
  const double J_tot = request.total_inertia;
  if (J_tot == 0.0 && (!(request.kp > 0.0) || request.kd < 0.0)) {
    throw InputError("", 0, "--servo-kp",
                     "an external plant in closed loop needs --servo-kp and --servo-kd");
  }
  PdGains gains;
  if (request.kp > 0.0) {
    gains.kp = request.kp;
  } else {
    const double f_c = request.bandwidth_hz;
    if (!(f_c > 0.0) || !(f_c < request.sample_rate_hz / 2)) {
      throw InputError("", 0, "--servo-bandwidth",
                       "must be positive and below fs/2, got " + format_double(f_c));
    }
    const double wc = 2.0 * std::numbers::pi * f_c;
    gains.kp = J_tot * wc * wc;
  }
  gains.kd =
      request.kd >= 0.0 ? request.kd : 2.0 * kPdServoDampingRatio * std::sqrt(gains.kp * J_tot);
  return gains;
}

}  // namespace frf
