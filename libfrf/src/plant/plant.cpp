// SPDX-License-Identifier: GPL-3.0-or-later
#include "frf/plant.hpp"

#include <algorithm>

namespace frf {

std::span<double> OutputBlock::get(Signal s) const {
  switch (s) {
    case Signal::pos_m:
      return pos_m;
    case Signal::vel_m:
      return vel_m;
    case Signal::acc_m:
      return acc_m;
    case Signal::pos_l:
      return pos_l;
  }
  return {};
}

bool Plant::provides(Signal s) const {
  const std::vector<Signal> have = outputs();
  return std::find(have.begin(), have.end(), s) != have.end();
}

}  // namespace frf
