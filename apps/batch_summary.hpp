// SPDX-License-Identifier: GPL-3.0-or-later
// The comparison a batch ends with (docs/FORMATS.md §8): its rows grouped by method, model or
// strategy, and by model and plant type.
#pragma once

#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "batch_results.hpp"

namespace frfkit::cli {

/// Throws frf::InputError("--compare") unless `compare` is method, model or strategy.
void check_compare(const std::string& compare);

/// `rows` grouped by (`compare` — method, model or strategy —, model, true plant type), each
/// group with its item count, failures by reason, median and worst max_param_rel_err (rows
/// with a true plant), median rms_log_error and seconds. Throws as check_compare does.
nlohmann::json batch_summary(const std::vector<ResultRow>& rows, const std::string& compare);

/// The summary as a fixed-width table, one line per group.
std::string summary_table(const nlohmann::json& summary);

}  // namespace frfkit::cli
