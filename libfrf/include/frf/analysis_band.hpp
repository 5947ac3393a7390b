// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once

#include <string>

#include "frf/frf.hpp"

namespace frf {

/// The band features and fits use when no `--band` is given, and why (docs/MATH.md §7.1).
struct AnalysisBand {
  double lo_hz = 0.0, hi_hz = 0.0;
  std::string reason;  ///< e.g. "whole FRF: every line has noise at most the level of |G| …"
};

/// The widest run (in octaves) of `frf`'s lines whose noise is at most the level of the
/// response (docs/MATH.md §7.1): the larger of the line's std √(std_re² + std_im²) and the
/// spread between neighbouring lines |G(k+1) − 2G(k) + G(k−1)|/√6 (with 100 lines or more), over
/// the larger of |G| and the median |G| within a factor 1.5 of the line's frequency (so that
/// neither a notch nor a peak sets the level), as a running median over 2w + 1 lines, w = max(2,
/// lines/200). An FRF without std, or whose every line qualifies, gives its whole range; so does
/// one with no qualifying run, with a reason that says so (the features then report what they find
/// there). `frf` must hold at least three lines (check_frf). O(lines · lines within the factor).
AnalysisBand analysis_band(const Frf& frf);

}  // namespace frf
