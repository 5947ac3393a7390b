// SPDX-License-Identifier: GPL-3.0-or-later
#include "match/parameter_covariance.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include <Eigen/Eigenvalues>
#include <nlohmann/json.hpp>

#include "common/json_lines.hpp"
#include "common/text.hpp"
#include "frf/error.hpp"

namespace match {
namespace {

using nlohmann::json;

[[noreturn]] void fail(const frf::JsonSource& src, const std::string& key,
                       const std::string& reason) {
  std::size_t line = frf::line_of_key(src.text, key, "covariance");
  if (line == 0) line = frf::line_of_key(src.text, "covariance");
  throw frf::InputError(src.name, line, "covariance." + key, reason);
}

std::vector<std::string> read_names(const json& cov, const frf::JsonSource& src) {
  const auto it = cov.find("parameters");
  if (it == cov.end() || !it->is_array() || it->empty()) {
    fail(src, "parameters", "needs a non-empty array of parameter names");
  }
  std::vector<std::string> names;
  for (const json& n : *it) {
    if (!n.is_string() || n.get<std::string>().empty()) {
      fail(src, "parameters", "every entry must be a parameter name, got " + n.dump());
    }
    if (std::find(names.begin(), names.end(), n.get<std::string>()) != names.end()) {
      fail(src, "parameters", "names " + n.dump() + " twice");
    }
    names.push_back(n.get<std::string>());
  }
  return names;
}

Eigen::MatrixXd read_matrix(const json& cov, std::size_t p, const frf::JsonSource& src) {
  const auto it = cov.find("matrix");
  if (it == cov.end() || !it->is_array() || it->size() != p) {
    fail(src, "matrix", "needs " + std::to_string(p) + " rows, one per parameter");
  }
  const auto n = static_cast<Eigen::Index>(p);
  Eigen::MatrixXd m(n, n);
  for (Eigen::Index a = 0; a < n; ++a) {
    const json& row = (*it)[static_cast<std::size_t>(a)];
    if (!row.is_array() || row.size() != p) {
      fail(src, "matrix",
           "row " + std::to_string(a + 1) + " needs " + std::to_string(p) + " numbers, got " +
               (row.is_array() ? std::to_string(row.size()) : row.dump()));
    }
    for (Eigen::Index b = 0; b < n; ++b) {
      const json& v = row[static_cast<std::size_t>(b)];
      if (!v.is_number() || !std::isfinite(v.get<double>())) {
        fail(src, "matrix",
             "entry (" + std::to_string(a + 1) + ", " + std::to_string(b + 1) +
                 ") must be a finite number, got " + v.dump());
      }
      m(a, b) = v.get<double>();
    }
  }
  return m;
}

void check_entries(const Eigen::MatrixXd& m, const frf::JsonSource& src) {
  for (Eigen::Index a = 0; a < m.rows(); ++a) {
    if (m(a, a) < 0.0) {
      fail(src, "matrix",
           "variance " + std::to_string(a + 1) + " is negative, " + frf::format_double(m(a, a)));
    }
  }
  for (Eigen::Index a = 0; a < m.rows(); ++a) {
    for (Eigen::Index b = 0; b < a; ++b) {
      const double scale = std::sqrt(m(a, a) * m(b, b));
      if (std::abs(m(a, b) - m(b, a)) > 1e-9 * scale) {
        fail(src, "matrix",
             "not symmetric at (" + std::to_string(a + 1) + ", " + std::to_string(b + 1) + ")");
      }
    }
  }
}

void check_matrix(const Eigen::MatrixXd& m, const frf::JsonSource& src) {
  check_entries(m, src);
  // On the correlations, so that parameters of different units weigh alike.
  Eigen::VectorXd inv_sd = m.diagonal().cwiseSqrt();
  for (Eigen::Index a = 0; a < inv_sd.size(); ++a)
    inv_sd(a) = inv_sd(a) > 0.0 ? 1.0 / inv_sd(a) : 0.0;
  const Eigen::MatrixXd r = inv_sd.asDiagonal() * m * inv_sd.asDiagonal();
  const double lowest = Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(r).eigenvalues()(0);
  if (lowest < -1e-9) {
    fail(src, "matrix",
         "not positive semi-definite (the correlations' eigenvalue " + frf::num(lowest) + ")");
  }
}

}  // namespace

ParameterCovariance parameter_covariance(const std::vector<std::pair<std::string, double>>& std,
                                         const std::vector<double>& row_major) {
  const std::size_t p = std.size();
  if (row_major.size() != p * p) {
    throw std::invalid_argument("parameter_covariance: " + std::to_string(row_major.size()) +
                                " values for " + std::to_string(p) + " parameters");
  }
  ParameterCovariance out;
  for (const auto& [name, sd] : std) out.names.push_back(name);
  const auto n = static_cast<Eigen::Index>(p);
  out.matrix =
      Eigen::Map<const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>>(
          row_major.data(), n, n);
  return out;
}

std::optional<ParameterCovariance> parse_parameter_covariance(const std::string& text,
                                                              const std::string& name) {
  json doc;
  try {
    doc = json::parse(text);
  } catch (const json::parse_error& e) {
    frf::throw_json_syntax_error(name, text, e.byte, e.what());
  }
  const auto cov = doc.is_object() ? doc.find("covariance") : doc.end();
  if (!doc.is_object() || cov == doc.end()) return std::nullopt;
  if (!cov->is_object()) {
    throw frf::InputError(name, frf::line_of_key(text, "covariance"), "covariance",
                          "must be an object {parameters, matrix}");
  }
  const frf::JsonSource src{text, name};
  ParameterCovariance out;
  out.names = read_names(*cov, src);
  out.matrix = read_matrix(*cov, out.names.size(), src);
  check_matrix(out.matrix, src);
  return out;
}

std::optional<ParameterCovariance> read_parameter_covariance(const std::string& path) {
  return parse_parameter_covariance(frf::read_json_text(path), path);
}

}  // namespace match
