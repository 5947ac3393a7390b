// SPDX-License-Identifier: GPL-3.0-or-later
// FFTW real-to-complex transforms for the estimators (welch.cpp, lpm.cpp): aligned buffers and
// a plan whose making and destruction share one process-wide lock, since FFTW's planner is not
// thread safe while its execution is (FFTW manual §5.4).
#pragma once

#include <fftw3.h>

#include <complex>
#include <cstddef>
#include <memory>
#include <vector>

namespace frf::detail {

struct FftwFree {
  void operator()(void* p) const { fftw_free(p); }
};
using RealBuffer = std::unique_ptr<double[], FftwFree>;
using ComplexBuffer = std::unique_ptr<std::complex<double>[], FftwFree>;

/// FFTW-aligned arrays of n (at least 1) elements. Throw std::bad_alloc.
RealBuffer real_buffer(std::size_t n);
ComplexBuffer complex_buffer(std::size_t n);

/// A real-to-complex plan of length n from `in` to `out` (n/2 + 1 lines), destroyed with the
/// object; made and destroyed under the library's FFTW planner lock, so that plans may be made
/// on several threads at once. Throws std::runtime_error when FFTW cannot plan.
class R2cPlan {
 public:
  R2cPlan(std::size_t n, double* in, std::complex<double>* out, unsigned flags);
  ~R2cPlan();
  R2cPlan(const R2cPlan&) = delete;
  R2cPlan& operator=(const R2cPlan&) = delete;
  R2cPlan(R2cPlan&&) = delete;
  R2cPlan& operator=(R2cPlan&&) = delete;

  /// Transforms `in` into `out` (both allocated as the plan's arrays were, e.g. by
  /// real_buffer and complex_buffer). Thread safe.
  void execute(double* in, std::complex<double>* out) const;

 private:
  fftw_plan plan_ = nullptr;
};

/// The smallest 2^a 3^b 5^c ≥ n (n ≥ 1): a length FFTW plans and runs fast, where a length
/// with a large prime factor (2 · 60 001 = 2 · 29 · 2069) takes several times as long.
std::size_t fast_fft_length(std::size_t n);

}  // namespace frf::detail
