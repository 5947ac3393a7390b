// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once

#include <cstddef>

#include "frf/time_log.hpp"

namespace frf {

/// What resampling did: the mean step and the worst relative jitter it removed.
struct ResampleReport {
  double step_s = 0.0;        ///< the mean step (t_last − t_0)/(n − 1) [s]
  double worst_jitter = 0.0;  ///< max |t_k − (t_0 + k·step)| / step before resampling
  std::size_t worst_row = 0;  ///< 0-based row of that sample
};

/// The log with every column linearly interpolated onto t_k = t_0 + k·step, the mean
/// step (docs/FORMATS.md §1, `--resample`). Needs a strictly increasing `t` with ≥ 2 rows
/// (as read_log checks); sample_rate_hz is set to 1/step.
TimeLog resample_to_mean_step(const TimeLog& log, ResampleReport* report = nullptr);

}  // namespace frf
