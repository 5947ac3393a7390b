// SPDX-License-Identifier: GPL-3.0-or-later
// The two-mass model's solves (fit_solve.hpp), without and with the extras.
#include "fit_solve.hpp"

namespace match::detail {

template void solve<ModelType::two_mass, false>(const FitLines&, const Theta<ModelType::two_mass>&,
                                                double, const FitOptions&, FitResult&);
template void solve<ModelType::two_mass, true>(const FitLines&, const Theta<ModelType::two_mass>&,
                                               double, const FitOptions&, FitResult&);

}  // namespace match::detail
