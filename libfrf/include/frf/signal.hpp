// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once

#include <array>
#include <optional>
#include <string_view>

namespace frf {

/// The measured channels a plant produces (docs/FORMATS.md §1 column names, motor side, SI).
enum class Signal {
  pos_m,  ///< motor angle [rad]
  vel_m,  ///< motor velocity [rad/s]
  acc_m,  ///< motor acceleration [rad/s²]
  pos_l,  ///< link (tip, "fake") angle [rad]
};

inline constexpr std::array<Signal, 4> kAllSignals = {Signal::pos_m, Signal::vel_m, Signal::acc_m,
                                                      Signal::pos_l};

/// The log column name of a signal ("acc_m", …).
std::string_view to_string(Signal s);
/// The signal named by a log column, or nothing for any other name.
std::optional<Signal> signal_from_string(std::string_view name);

}  // namespace frf
