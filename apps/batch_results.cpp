// SPDX-License-Identifier: GPL-3.0-or-later
#include "batch_results.hpp"

#include <charconv>
#include <fstream>
#include <limits>
#include <ostream>

#include "common/atomic_file.hpp"
#include "frf/error.hpp"

namespace frfkit::cli {
namespace {

constexpr std::string_view kFormat = "frfkit.batch/1";

std::vector<std::string> results_columns() {
  std::vector<std::string> c = {"row",      "log",        "model",        "method",
                                "strategy", "true_plant", "options",      "status",
                                "reason",   "seconds",    "rms_log_error"};
  c.insert(c.end(), kBatchParameterColumns.begin(), kBatchParameterColumns.end());
  c.emplace_back("max_param_rel_err");
  c.emplace_back("true_plant_model");
  return c;
}

std::string number(const std::optional<double>& v) {
  return v ? frf::format_double(*v) : std::string();
}

std::string results_line(const ResultRow& r) {
  const ManifestItem& i = r.item;
  std::string line = std::to_string(i.row);
  for (const std::string* f : {&i.log, &i.model, &i.method, &i.strategy, &i.true_plant, &i.options,
                               &r.status, &r.reason}) {
    line += "," + csv_field(*f);
  }
  line += "," + frf::format_double(r.seconds) + "," + number(r.rms_log_error);
  for (const std::string& name : kBatchParameterColumns) {
    const auto it = r.parameters.find(name);
    line += "," + (it == r.parameters.end() ? std::string() : frf::format_double(it->second));
  }
  return line + "," + number(r.max_param_rel_err) + "," + csv_field(r.true_plant_model);
}

double read_number(const std::string& text, const std::string& path, std::size_t line,
                   const std::string& field) {
  double v = 0.0;
  const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), v);
  if (ec != std::errc() || end != text.data() + text.size()) {
    throw frf::InputError(path, line, field, "not a number: '" + text + "'");
  }
  return v;
}

ResultRow results_row(const std::vector<std::string>& f, const std::string& path,
                      std::size_t line) {
  const std::vector<std::string> names = results_columns();
  if (f.size() != names.size()) {
    throw frf::InputError(
        path, line, "csv",
        std::to_string(f.size()) + " fields, expected " + std::to_string(names.size()));
  }
  const auto optional = [&](std::size_t c) -> std::optional<double> {
    if (f[c].empty()) return std::nullopt;
    return read_number(f[c], path, line, names[c]);
  };
  ResultRow r{.item = {.row = static_cast<std::size_t>(read_number(f[0], path, line, "row")),
                       .line = 0,
                       .log = f[1],
                       .model = f[2],
                       .method = f[3],
                       .strategy = f[4],
                       .true_plant = f[5],
                       .options = f[6]},
              .status = f[7],
              .reason = f[8],
              .seconds = read_number(f[9], path, line, "seconds"),
              .rms_log_error = optional(10),
              .parameters = {},
              .max_param_rel_err = optional(11 + kBatchParameterColumns.size()),
              .true_plant_model = f.back()};
  for (std::size_t p = 0; p < kBatchParameterColumns.size(); ++p) {
    if (const auto v = optional(11 + p)) r.parameters[kBatchParameterColumns[p]] = *v;
  }
  return r;
}

/// Reads one "# key: value" line into `h`; false when it is not one.
bool read_header_line(const std::string& text, ResultsHeader& h, const std::string& path,
                      std::size_t line) {
  if (text.rfind("# ", 0) != 0) return false;
  const std::size_t colon = text.find(": ");
  const std::string key = text.substr(2, colon - 2);
  const std::string value = colon == std::string::npos ? "" : text.substr(colon + 2);
  if (key == "format" && value != kFormat) {
    throw frf::InputError(path, line, "format", "expected " + std::string(kFormat));
  }
  if (key == "manifest_sha256") h.manifest_sha256 = value;
  if (key == "manifest_rows") {
    h.manifest_rows = static_cast<std::size_t>(read_number(value, path, line, key));
  }
  if (key == "shard") {
    const std::size_t slash = value.find('/');
    h.shard = static_cast<std::size_t>(read_number(value.substr(0, slash), path, line, key));
    h.shards = static_cast<std::size_t>(
        read_number(slash == std::string::npos ? "" : value.substr(slash + 1), path, line, key));
  }
  return true;
}

}  // namespace

void write_results_header(std::ostream& out, const ResultsHeader& header) {
  out << "# format: " << kFormat << "\n# manifest_sha256: " << header.manifest_sha256
      << "\n# manifest_rows: " << header.manifest_rows << "\n# shard: " << header.shard << "/"
      << header.shards << "\n";
  const std::vector<std::string> names = results_columns();
  for (std::size_t c = 0; c < names.size(); ++c) out << (c == 0 ? "" : ",") << names[c];
  out << "\n";
}

void write_result_rows(std::ostream& out, const std::vector<ResultRow>& rows) {
  for (const ResultRow& r : rows) out << results_line(r) << "\n";
}

void write_results(const std::string& path, const ResultsHeader& header,
                   const std::vector<ResultRow>& rows) {
  frf::write_file_atomically(path, [&](std::ostream& out) {
    write_results_header(out, header);
    write_result_rows(out, rows);
  });
}

ResultsFile read_results(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw frf::InputError(path, 0, "results", "cannot open");
  ResultsFile file;
  std::string text;
  std::size_t line = 0;
  bool header_seen = false;
  bool format_seen = false;
  file.header.manifest_rows = std::numeric_limits<std::size_t>::max();  // until its line
  while (std::getline(in, text)) {
    ++line;
    format_seen = format_seen || text.rfind("# format: ", 0) == 0;
    if (read_header_line(text, file.header, path, line)) continue;
    if (!header_seen) {
      if (split_csv_record(text, path, line) != results_columns()) {
        throw frf::InputError(path, line, "header", "not a frfkit batch results header");
      }
      header_seen = true;
      continue;
    }
    file.rows.push_back(results_row(split_csv_record(text, path, line), path, line));
  }
  if (!header_seen || !format_seen || file.header.manifest_sha256.empty() ||
      file.header.manifest_rows == std::numeric_limits<std::size_t>::max()) {
    throw frf::InputError(path, line, "header",
                          "not a frfkit batch results file (it needs the # format, "
                          "manifest_sha256 and manifest_rows lines)");
  }
  return file;
}

}  // namespace frfkit::cli
