// SPDX-License-Identifier: GPL-3.0-or-later
#include "frf/signal.hpp"

#include "common/enum_names.hpp"

namespace frf {

constexpr frfkit::EnumNames<Signal, 4> kSignalNames{{{{Signal::pos_m, "pos_m"},
                                                      {Signal::vel_m, "vel_m"},
                                                      {Signal::acc_m, "acc_m"},
                                                      {Signal::pos_l, "pos_l"}}}};

std::string_view to_string(Signal s) { return kSignalNames.name(s); }

std::optional<Signal> signal_from_string(std::string_view name) { return kSignalNames.value(name); }

}  // namespace frf
