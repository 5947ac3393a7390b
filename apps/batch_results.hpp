// SPDX-License-Identifier: GPL-3.0-or-later
// The batch results file (docs/FORMATS.md §8): one row per item and method, written and read
// back (for --resume and batch-merge).
#pragma once

#include <cstddef>
#include <iosfwd>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "batch_manifest.hpp"

namespace frfkit::cli {

/// The parameter columns, every model's parameters (docs/FORMATS.md §4), in this order.
inline const std::vector<std::string> kBatchParameterColumns = {"J_m", "J_g", "J_l", "k_g",
                                                                "k_l", "d_g", "d_l"};

/// One result row: the item's manifest fields (method the one used, `all` expanded) and outcome.
struct ResultRow {
  ManifestItem item;
  std::string status;  ///< ok | failed
  std::string
      reason;  ///< failed: "<status>: <message>", e.g. "input: log.csv:7: acc_m: not a number"
  double seconds = 0.0;
  std::optional<double> rms_log_error;
  std::map<std::string, double> parameters;
  std::optional<double> max_param_rel_err;
  std::string true_plant_model;  ///< the true plant's `model`, empty without one
};

/// What the `# key: value` lines of a results file say: which manifest and which shard.
struct ResultsHeader {
  std::string manifest_sha256;
  std::size_t manifest_rows = 0;
  std::size_t shard = 1, shards = 1;  ///< K/N
};

/// A results file read back.
struct ResultsFile {
  ResultsHeader header;
  std::vector<ResultRow> rows;
};

/// Writes `rows` (sorted by manifest row, each row's methods in their order) atomically.
void write_results(const std::string& path, const ResultsHeader& header,
                   const std::vector<ResultRow>& rows);

/// The `# key: value` lines and the column header of a results file.
void write_results_header(std::ostream& out, const ResultsHeader& header);

/// Result rows, one line each, as write_results writes them.
void write_result_rows(std::ostream& out, const std::vector<ResultRow>& rows);

/// Reads a results file written by write_results. Throws frf::InputError(path, line, field).
ResultsFile read_results(const std::string& path);

}  // namespace frfkit::cli
