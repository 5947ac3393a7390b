// SPDX-License-Identifier: GPL-3.0-or-later
#include "batch_summary.hpp"

#include <algorithm>
#include <array>
#include <cstdio>
#include <map>
#include <optional>
#include <sstream>
#include <tuple>

#include "frf/error.hpp"

namespace frfkit::cli {
namespace {

/// The median of `v` (the mean of the middle two for an even count); nothing when empty.
std::optional<double> median_of(std::vector<double> v) {
  if (v.empty()) return std::nullopt;
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 == 1 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

nlohmann::json value_or_null(const std::optional<double>& v) {
  return v ? nlohmann::json(*v) : nlohmann::json();
}

/// The row's group under `compare`; a two-mass row without a strategy used lowest_pair.
std::string grouped_by(const ResultRow& r, const std::string& compare) {
  if (compare == "method") return r.item.method;
  if (compare == "model") return r.item.model;
  if (r.item.strategy.empty() && r.item.model == "two_mass") return "lowest_pair";
  return r.item.strategy;
}

nlohmann::json group_json(const std::vector<const ResultRow*>& rows) {
  std::vector<double> err, rms, seconds;
  std::map<std::string, int> failures;
  int failed = 0;
  for (const ResultRow* r : rows) {
    seconds.push_back(r->seconds);
    if (r->status != "ok") {
      ++failed;
      ++failures[r->reason.substr(0, r->reason.find(':'))];
      continue;
    }
    if (r->rms_log_error) rms.push_back(*r->rms_log_error);
    if (r->max_param_rel_err) err.push_back(*r->max_param_rel_err);
  }
  return {
      {"rows", rows.size()},
      {"ok", rows.size() - static_cast<std::size_t>(failed)},
      {"failed", failed},
      {"failures", failures},
      {"median_max_param_rel_err", value_or_null(median_of(err))},
      {"worst_max_param_rel_err",
       err.empty() ? nlohmann::json() : nlohmann::json(*std::max_element(err.begin(), err.end()))},
      {"median_rms_log_error", value_or_null(median_of(rms))},
      {"median_seconds", value_or_null(median_of(seconds))}};
}

std::string cell(const nlohmann::json& v, const char* format) {
  if (v.is_null()) return "-";
  std::array<char, 32> text{};
  std::snprintf(text.data(), text.size(), format, v.get<double>());
  return text.data();
}

}  // namespace

void check_compare(const std::string& compare) {
  if (compare != "method" && compare != "model" && compare != "strategy") {
    throw frf::InputError(
        "", 0, "--compare",
        "unknown grouping '" + compare + "' (expected method, model or strategy)");
  }
}

nlohmann::json batch_summary(const std::vector<ResultRow>& rows, const std::string& compare) {
  check_compare(compare);
  std::map<std::tuple<std::string, std::string, std::string>, std::vector<const ResultRow*>> groups;
  for (const ResultRow& r : rows) {
    const std::string plant = r.true_plant_model.empty() ? "unknown" : r.true_plant_model;
    groups[{grouped_by(r, compare), r.item.model, plant}].push_back(&r);
  }
  nlohmann::json list = nlohmann::json::array();
  for (const auto& [key, members] : groups) {
    nlohmann::json g = group_json(members);
    g[compare] = std::get<0>(key).empty() ? "(none)" : std::get<0>(key);
    g["model"] = std::get<1>(key);
    g["plant_type"] = std::get<2>(key);
    list.push_back(g);
  }
  return {{"compare", compare}, {"rows", rows.size()}, {"groups", list}};
}

std::string summary_table(const nlohmann::json& summary) {
  const std::string compare = summary["compare"];
  std::ostringstream t;
  std::array<char, 256> line{};
  std::snprintf(line.data(), line.size(), "%-14s %-11s %-11s %5s %4s %6s %11s %11s %10s %8s\n",
                compare.c_str(), "model", "plant", "rows", "ok", "failed", "median_err",
                "worst_err", "median_rms", "median_s");
  t << line.data();
  for (const nlohmann::json& g : summary["groups"]) {
    std::snprintf(
        line.data(), line.size(), "%-14s %-11s %-11s %5d %4d %6d %11s %11s %10s %8s\n",
        g[compare].get<std::string>().c_str(), g["model"].get<std::string>().c_str(),
        g["plant_type"].get<std::string>().c_str(), g["rows"].get<int>(), g["ok"].get<int>(),
        g["failed"].get<int>(), cell(g["median_max_param_rel_err"], "%.3g").c_str(),
        cell(g["worst_max_param_rel_err"], "%.3g").c_str(),
        cell(g["median_rms_log_error"], "%.3g").c_str(), cell(g["median_seconds"], "%.3f").c_str());
    t << line.data();
    for (const auto& [reason, count] : g["failures"].items()) {
      t << "    failed " << count.get<int>() << "x: " << reason << "\n";
    }
  }
  return t.str();
}

}  // namespace frfkit::cli
