// SPDX-License-Identifier: GPL-3.0-or-later
#include "fftw_r2c.hpp"

#include <algorithm>
#include <mutex>
#include <new>
#include <stdexcept>

namespace frf::detail {
namespace {

// Every plan of the library is made and destroyed under this lock.
std::mutex& planner_mutex() {
  static std::mutex m;
  return m;
}

// std::complex<double> and fftw_complex share their layout (FFTW manual §4.1.1).
fftw_complex* as_fftw(std::complex<double>* p) { return reinterpret_cast<fftw_complex*>(p); }

}  // namespace

RealBuffer real_buffer(std::size_t n) {
  RealBuffer b(fftw_alloc_real(std::max<std::size_t>(n, 1)));
  if (!b) throw std::bad_alloc();
  return b;
}

ComplexBuffer complex_buffer(std::size_t n) {
  ComplexBuffer b(
      reinterpret_cast<std::complex<double>*>(fftw_alloc_complex(std::max<std::size_t>(n, 1))));
  if (!b) throw std::bad_alloc();
  return b;
}

R2cPlan::R2cPlan(std::size_t n, double* in, std::complex<double>* out, unsigned flags) {
  const std::lock_guard<std::mutex> lock(planner_mutex());
  plan_ = fftw_plan_dft_r2c_1d(static_cast<int>(n), in, as_fftw(out), flags);
  if (plan_ == nullptr) throw std::runtime_error("FFTW could not plan a transform");
}

R2cPlan::~R2cPlan() {
  if (plan_ != nullptr) {
    const std::lock_guard<std::mutex> lock(planner_mutex());
    fftw_destroy_plan(plan_);
  }
}

void R2cPlan::execute(double* in, std::complex<double>* out) const {
  fftw_execute_dft_r2c(plan_, in, as_fftw(out));
}

std::size_t fast_fft_length(std::size_t n) {
  std::size_t best = 1;
  while (best < n) best *= 2;
  for (std::size_t p5 = 1; p5 < best; p5 *= 5) {
    for (std::size_t p35 = p5; p35 < best; p35 *= 3) {
      std::size_t m = p35;
      while (m < n) m *= 2;
      best = std::min(best, m);
    }
  }
  return best;
}

}  // namespace frf::detail
