// SPDX-License-Identifier: GPL-3.0-or-later
// identify's flags parsed from an argument list, for callers other than the command line (the
// Python module's keyword arguments, python/): the same flag set, rules and defaults.
#pragma once

#include <string>
#include <vector>

#include "estimate.hpp"
#include "match_pipeline.hpp"

namespace frfkit::cli {

/// The estimation and matching flags of `frfkit identify`.
struct IdentifyFlags {
  EstimateFlags estimate;
  MatchFlags match;
};

/// Parses `args` (e.g. {"--segment-samples", "8192", "--model", "two_mass"}) with identify's
/// flags, starting from their defaults, and validates the matching ones. Throws frf::InputError
/// naming the flag ("--bogus: …", "--model: …").
IdentifyFlags parse_identify_flags(const std::vector<std::string>& args);

}  // namespace frfkit::cli
