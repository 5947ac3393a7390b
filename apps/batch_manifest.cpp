// SPDX-License-Identifier: GPL-3.0-or-later
#include "batch_manifest.hpp"

#include <algorithm>
#include <array>
#include <filesystem>
#include <fstream>
#include <optional>

#include "frf/error.hpp"
#include "io/csv_table.hpp"
#include "match/sha256.hpp"

namespace frfkit::cli {
namespace {

constexpr std::array<std::string_view, 6> kManifestColumns = {"log",      "model",      "method",
                                                              "strategy", "true_plant", "options"};

// Indices into kManifestColumns (a namespace of their own: the command line builds as unity
// batches, where kLog and the like are taken).
namespace manifest_column {
enum : std::size_t { log, model, method, strategy, true_plant, options };
}  // namespace manifest_column

/// Where each manifest column is in the header (options may be absent). A column of another
/// name is refused: a misspelt "option" would otherwise drop the item's flags unseen.
std::array<std::optional<std::size_t>, 6> manifest_columns(const std::vector<std::string>& header,
                                                           const std::string& path) {
  for (const std::string& name : header) {
    if (std::find(kManifestColumns.begin(), kManifestColumns.end(), name) ==
        kManifestColumns.end()) {
      throw frf::InputError(path, 1, "header",
                            "unknown column '" + name +
                                "' (expected log, model, method, strategy, true_plant, options)");
    }
  }
  std::array<std::optional<std::size_t>, 6> at;
  for (std::size_t c = 0; c < kManifestColumns.size(); ++c) {
    const auto it = std::find(header.begin(), header.end(), kManifestColumns[c]);
    if (it != header.end()) at[c] = static_cast<std::size_t>(it - header.begin());
    if (!at[c] && c != manifest_column::options) {
      throw frf::InputError(path, 1, "header",
                            "missing column '" + std::string(kManifestColumns[c]) + "'");
    }
  }
  return at;
}

/// One row's fields by column, without the blanks around them (a spreadsheet's padding).
ManifestItem manifest_item(const std::vector<std::string>& fields,
                           const std::array<std::optional<std::size_t>, 6>& at,
                           const std::string& path, std::size_t line) {
  const auto field = [&](std::size_t c) {
    return at[c] ? std::string(frf::detail::trim(fields[*at[c]])) : std::string();
  };
  namespace col = manifest_column;
  ManifestItem item{.line = line,
                    .log = field(col::log),
                    .model = field(col::model),
                    .method = field(col::method),
                    .strategy = field(col::strategy),
                    .true_plant = field(col::true_plant),
                    .options = field(col::options)};
  for (const std::size_t c : {col::log, col::model, col::method}) {
    if (field(c).empty()) {
      throw frf::InputError(path, line, std::string(kManifestColumns[c]), "empty");
    }
  }
  return item;
}

}  // namespace

std::string Manifest::resolve(const std::string& relative) const {
  const std::filesystem::path p(relative);
  return p.is_absolute() ? relative : (std::filesystem::path(folder) / p).string();
}

std::vector<std::string> split_csv_record(std::string_view text, const std::string& file,
                                          std::size_t line) {
  std::vector<std::string> fields(1);
  std::size_t i = 0;
  while (i < text.size()) {
    const char c = text[i++];
    if (c == ',') {
      fields.emplace_back();
    } else if (c == '"' && fields.back().empty()) {
      while (true) {
        if (i >= text.size()) throw frf::InputError(file, line, "csv", "unclosed quote");
        if (text[i] == '"' && (i + 1 >= text.size() || text[i + 1] != '"')) break;
        if (text[i] == '"') ++i;  // a doubled quote stands for one
        fields.back() += text[i++];
      }
      ++i;
      if (i < text.size() && text[i] != ',') {
        throw frf::InputError(file, line, "csv", "text after a closing quote");
      }
    } else {
      fields.back() += c;
    }
  }
  return fields;
}

std::string csv_field(std::string_view field) {
  if (field.find_first_of(",\"\r\n") == std::string_view::npos) return std::string(field);
  std::string quoted = "\"";
  for (const char c : field) {
    if (c == '"') quoted += '"';
    quoted += c;
  }
  return quoted + "\"";
}

Manifest read_manifest(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw frf::InputError(path, 0, "manifest", "cannot open");
  Manifest m{.path = path,
             .folder = std::filesystem::path(path).parent_path().string(),
             .sha256 = match::sha256_file(path),
             .items = {}};
  std::string text;
  std::size_t line = 0;
  std::vector<std::string> header;
  std::array<std::optional<std::size_t>, 6> at;
  while (std::getline(in, text)) {
    ++line;
    if (!text.empty() && text.back() == '\r') text.pop_back();
    if (line == 1 && text.rfind("\xEF\xBB\xBF", 0) == 0) text.erase(0, 3);  // a UTF-8 BOM
    if (text.find_first_not_of(" \t") == std::string::npos) continue;
    std::vector<std::string> fields = split_csv_record(text, path, line);
    if (header.empty()) {
      header = std::move(fields);
      at = manifest_columns(header, path);
      continue;
    }
    if (fields.size() != header.size()) {
      throw frf::InputError(path, line, "csv",
                            std::to_string(fields.size()) + " fields, the header has " +
                                std::to_string(header.size()));
    }
    ManifestItem item = manifest_item(fields, at, path, line);
    item.row = m.items.size();
    m.items.push_back(std::move(item));
  }
  if (header.empty()) throw frf::InputError(path, 1, "header", "missing: the file is empty");
  return m;
}

}  // namespace frfkit::cli
