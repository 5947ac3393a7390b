// SPDX-License-Identifier: GPL-3.0-or-later
#include "frf/signal.hpp"

namespace frf {

std::string_view to_string(Signal s) {
  switch (s) {
    case Signal::pos_m:
      return "pos_m";
    case Signal::vel_m:
      return "vel_m";
    case Signal::acc_m:
      return "acc_m";
    case Signal::pos_l:
      return "pos_l";
  }
  return "?";
}

std::optional<Signal> signal_from_string(std::string_view name) {
  for (const Signal s : kAllSignals) {
    if (to_string(s) == name) return s;
  }
  return std::nullopt;
}

}  // namespace frf
