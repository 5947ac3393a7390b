// SPDX-License-Identifier: GPL-3.0-or-later
#include "common/text.hpp"

#include <algorithm>
#include <array>
#include <charconv>
#include <cmath>
#include <numbers>

#include "frf/error.hpp"

namespace frf {
namespace {

constexpr int kMessageDigits = 6;
constexpr double kDbPerNeper = 20.0 / std::numbers::ln10;
constexpr double kDegPerRad = 180.0 / std::numbers::pi;

}  // namespace

std::string num(double v) {
  // std::to_chars: no stream and no locale, so that a message costs little beside its arithmetic.
  std::array<char, 32> buf{};
  const auto r = std::to_chars(buf.data(), buf.data() + buf.size(), v, std::chars_format::general,
                               kMessageDigits);
  return {buf.data(), r.ptr};
}

std::string band_text(double lo_hz, double hi_hz) { return num(lo_hz) + "–" + num(hi_hz) + " Hz"; }

void fail(const std::string& field, const std::string& reason) {
  throw InputError("", 0, field, reason);
}

double coherence_weight(double coherence) {
  return coherence / (1.0 - std::min(coherence, kMaxWeightCoherence));
}

RmsFigures rms_figures(double sum_re2, double sum_im2, std::size_t n) {
  const auto k = static_cast<double>(n);
  return {std::sqrt((sum_re2 + sum_im2) / k), kDbPerNeper * std::sqrt(sum_re2 / k),
          kDegPerRad * std::sqrt(sum_im2 / k)};
}

}  // namespace frf
