// SPDX-License-Identifier: GPL-3.0-or-later
// A model file's `covariance` (docs/FORMATS.md §4; docs/MATH.md §8.4), read back for what the
// uncertainty means for tracking (match/tracking_uncertainty.hpp).
#pragma once

#include <optional>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Core>

namespace match {

/// The covariance of a fit's parameters, SI, rows and columns named as docs/FORMATS.md §4's
/// `covariance.parameters` (a model's parameters, and `delay_s`, `d_m` when fitted).
struct ParameterCovariance {
  std::vector<std::string> names;
  Eigen::MatrixXd matrix;  ///< symmetric, names.size() square
};

/// The covariance a fit returns (FitResult::std's names, FitResult::covariance row-major).
/// Throws std::invalid_argument unless `row_major` has std.size()² values.
ParameterCovariance parameter_covariance(const std::vector<std::pair<std::string, double>>& std,
                                         const std::vector<double>& row_major);

/// The `covariance` of a `frfkit.model/1` text, or std::nullopt when it has none (a closed-form
/// model). Throws frf::InputError naming `name`, the line and the field for a malformed one:
/// "m.json:40: covariance.matrix: row 2 needs 7 numbers, got 6", a non-finite or asymmetric
/// entry (beyond 1e-9 of the diagonal's scale), a negative variance, a matrix that is not positive
/// semi-definite (its correlations' lowest eigenvalue below −1e-9), a repeated or empty name.
std::optional<ParameterCovariance> parse_parameter_covariance(const std::string& text,
                                                              const std::string& name);

/// The same from a file (frf::InputError "cannot open" when it cannot be read).
std::optional<ParameterCovariance> read_parameter_covariance(const std::string& path);

}  // namespace match
