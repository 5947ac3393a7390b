// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once

#include <complex>
#include <cstddef>
#include <memory>
#include <optional>
#include <span>
#include <string_view>
#include <vector>

#include "frf/frf.hpp"

namespace frf {

/// Segment windows, periodic (DFT-even) as scipy.signal.get_window(name, N): the symmetric
/// window of N + 1 points without its last point.
enum class Window {
  hann,         ///< 0.5 − 0.5 cos(2πj/N)
  hamming,      ///< 0.54 − 0.46 cos(2πj/N)
  flattop,      ///< scipy's five-term flat top (amplitude-accurate, wide main lobe)
  rectangular,  ///< all ones (scipy "boxcar")
};
/// The flag / metadata name of a window ("hann", "hamming", "flattop", "rectangular").
std::string_view to_string(Window w);
/// The window of that name, or nothing for any other name.
std::optional<Window> window_from_string(std::string_view name);
/// The N window values w_0 … w_{N−1} (empty for N = 0).
std::vector<double> window_values(Window w, std::size_t n);

/// What is removed from each segment before it is windowed (scipy's `detrend` argument).
enum class Detrend {
  none,    ///< nothing
  mean,    ///< the segment mean (scipy 'constant')
  linear,  ///< the least-squares straight line (scipy 'linear')
};
/// The flag name of a detrend ("none", "mean", "linear").
std::string_view to_string(Detrend d);
/// The detrend of that name, or nothing for any other name.
std::optional<Detrend> detrend_from_string(std::string_view name);

/// How records are cut into Welch segments (docs/MATH.md §6; docs/FORMATS.md §5 `estimate` flags).
struct WelchOptions {
  /// Samples per segment (the DFT length); the line spacing is fs / segment_samples.
  /// 0: the longest power of two within a quarter of the record.
  std::size_t segment_samples = 0;
  /// Fraction of a segment shared with the next one, in [0, 1); the step between segment
  /// starts is segment_samples − floor(overlap · segment_samples).
  double overlap = 0.5;
  /// Window applied to each segment after detrending.
  Window window = Window::hann;
  /// What is removed from each segment.
  Detrend detrend = Detrend::mean;

  /// Throws InputError (file "", field "--segment-samples" or "--overlap") when segment_samples
  /// is 1…3 or longer than the record ("--segment-samples: 8192 is longer than the record (5000
  /// samples)"), or overlap is not in [0, 1). With segment_samples = 0 it throws (field
  /// "record") when the record has fewer than 16 samples.
  void validate(std::size_t record_samples) const;
  /// The segment length used for a record of that length: segment_samples, or the default.
  std::size_t resolved_segment_samples(std::size_t record_samples) const;
};

/// Averaged one-sided cross and auto spectra (density scaling, as scipy.signal.csd / welch
/// with scaling='density', average='mean') of an input u, an output y and optionally an
/// instrument r (the closed-loop reference), over every segment of every record added.
///
/// ```cpp
/// const frf::TimeLog log = frf::read_log("log.csv");
/// const std::vector<double>& u = log.column("tau_m");
/// frf::WelchSpectra s(1000.0, {.segment_samples = 8192}, u.size());
/// s.add_record(u, log.column("acc_m"));
/// const frf::Frf h = frf::estimate_frf(s, frf::Estimator::h1);
/// ```
///
/// The FFTW plan (real to complex, FFTW_ESTIMATE: a measured plan transforms about 5 % faster
/// but costs 0.3 s to make at 8192 points, more than all the transforms of a 1e7-sample log)
/// and all scratch buffers are made in the constructor: add_record allocates nothing. Cost per
/// segment: one r2c transform of segment_samples points per channel plus O(segment_samples)
/// work. Not thread-safe; distinct objects may be used on distinct threads (planning is
/// serialised inside the library).
class WelchSpectra {
 public:
  /// Throws InputError for a sample rate that is not positive and finite (field "--fs") and as
  /// options.validate(record_samples). `record_samples` is the length the default segment is
  /// computed from (with several records, the shortest).
  WelchSpectra(double sample_rate_hz, const WelchOptions& options, std::size_t record_samples);
  ~WelchSpectra();
  WelchSpectra(WelchSpectra&&) noexcept;
  WelchSpectra& operator=(WelchSpectra&&) noexcept;
  WelchSpectra(const WelchSpectra&) = delete;
  WelchSpectra& operator=(const WelchSpectra&) = delete;

  /// Adds the segments of one record; several records of one experiment are averaged together
  /// (the averages add). r is empty, or given for every record. Throws InputError, leaving the
  /// spectra unchanged, when: the record is shorter than one segment ("record: 3000 samples is
  /// shorter than one segment (4096)"); y or r has another length than u (field "output" /
  /// "ref"); a sample is not finite (field "input" / "output" / "ref", naming the sample
  /// counted from 0); the input is zero or constant, or nothing of it is left after
  /// detrending (field "input", "… (no excitation)"); r is given for some records only.
  void add_record(std::span<const double> u, std::span<const double> y,
                  std::span<const double> r = {});

  /// Segments averaged so far.
  std::size_t averages() const { return averages_; }
  /// Whether the records carried a reference r.
  bool has_reference() const { return has_reference_; }
  double sample_rate_hz() const { return sample_rate_hz_; }
  const WelchOptions& options() const { return options_; }
  /// The segment length in use (options().segment_samples resolved).
  std::size_t segment_samples() const { return nperseg_; }
  /// Lines k fs / segment_samples, k = 0 … segment_samples / 2.
  std::vector<double> freq_hz() const;

  /// The averaged spectra on the lines of freq_hz() [unit²/Hz]: Suu, Syy, and
  /// Suy = E[conj(U) Y] (scipy.signal.csd(u, y) convention); with a reference also Srr,
  /// Sru = E[conj(R) U] and Sry = E[conj(R) Y] (empty without one). All zero before any record.
  std::vector<double> Suu() const;
  std::vector<double> Syy() const;
  std::vector<std::complex<double>> Suy() const;
  std::vector<double> Srr() const;
  std::vector<std::complex<double>> Sru() const;
  std::vector<std::complex<double>> Sry() const;

 private:
  struct Impl;
  double sample_rate_hz_;
  WelchOptions options_;
  std::size_t nperseg_ = 0;
  std::size_t averages_ = 0;
  bool has_reference_ = false;
  std::unique_ptr<Impl> impl_;
};

/// FRF estimators of docs/MATH.md §6 from Welch spectra.
enum class Estimator {
  h1,           ///< Suy / Suu: unbiased for output noise
  h2,           ///< Syy / Syu: unbiased for input noise
  hv,           ///< total least squares, between H1 and H2
  closed_loop,  ///< Sry / Sru: unbiased under feedback (needs the reference r)
};
/// The flag / metadata name ("h1", "h2", "hv", "closed_loop").
std::string_view to_string(Estimator e);
/// The estimator of that name, or nothing for any other (also for "dft" and "lpm", which are
/// not Welch estimators).
std::optional<Estimator> estimator_from_string(std::string_view name);

/// The FRF (output over input) from the spectra on the lines strictly inside (0, fs/2).
///
/// coherence: γ² = |Suy|² / (Suu Syy) for h1, h2, hv; for closed_loop |Sry|² / (Srr Syy), the
/// part of the output the reference explains (0 where a denominator is 0). std_re = std_im =
/// √var with docs/MATH.md §6's var ≈ (1 − γ²) / (2 n_avg γ²) |H|² (the complex error is taken as
/// circular: each part carries the variance of |H|; +inf where γ² = 0); for closed_loop the
/// same formula's instrumental-variable form var = Srr Svv / (2 n_avg |Sru|²) with the residual
/// Svv = Syy − 2 Re(conj(H) Suy) + |H|² Suu (it reduces to the H1 formula when r = u).
/// Metadata: estimator, window, segment_samples, overlap, averages, sample_rate_hz
/// (docs/FORMATS.md §2). Throws InputError (field "ref") for closed_loop without a reference, and
/// std::logic_error when no record was added.
Frf estimate_frf(const WelchSpectra& s, Estimator e);

/// The single-record ratio of DFTs Y_k / U_k (rectangular window, the whole record, no
/// detrend) on the lines k fs / N within [f0_hz, f1_hz] and strictly inside (0, fs/2) that carry
/// excitation: |U_k|² within 40 dB of the input's strong lines (excitation_level(), so a
/// multisine's empty lines are left out); coherence, std_re and std_im empty (a single record
/// has no noise estimate). Metadata: estimator dft, window rectangular,
/// segment_samples N, overlap 0, averages 1, sample_rate_hz. Throws InputError as
/// WelchSpectra::add_record for the samples, for a bad sample rate ("--fs"), and (field "band")
/// when f0_hz, f1_hz are not finite with 0 ≤ f0_hz < f1_hz or no excited line lies in the band.
Frf dft_frf(std::span<const double> u, std::span<const double> y, double sample_rate_hz,
            double f0_hz, double f1_hz);

}  // namespace frf
