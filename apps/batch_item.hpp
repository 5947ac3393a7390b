// SPDX-License-Identifier: GPL-3.0-or-later
// One batch item (docs/FORMATS.md §8): identify its log in memory, once per method, and score
// the parameters against its true plant.
#pragma once

#include <vector>

#include "batch_manifest.hpp"
#include "batch_results.hpp"

namespace frfkit::cli {

/// The result rows of `item`: one, or one per match method for method `all`. Its log is
/// estimated once (identify's flags: the defaults, then the item's `options`) and matched by
/// each method. Never throws for the item's own faults: bad options, an unreadable log or plant,
/// and numerical failures are `failed` rows whose reason starts with the status ("input", the
/// match status, or "internal_error"). Thread safe.
std::vector<ResultRow> run_batch_item(const Manifest& manifest, const ManifestItem& item);

}  // namespace frfkit::cli
