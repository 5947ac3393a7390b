// SPDX-License-Identifier: GPL-3.0-or-later
#include "frf/runner.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <optional>
#include <span>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "common/enum_names.hpp"
#include "common/text.hpp"
#include "frf/error.hpp"
#include "frf/sensor.hpp"

namespace frf {

constexpr frfkit::EnumNames<Injection, 2> kInjectionNames{
    {{{Injection::torque, "torque"}, {Injection::reference, "reference"}}}};

std::string_view to_string(Injection i) { return kInjectionNames.name(i); }

std::optional<Injection> injection_from_string(std::string_view name) {
  return kInjectionNames.value(name);
}

void RunOptions::validate() const {
  if (closed_loop) {
    if (!(servo_kp > 0.0) || !std::isfinite(servo_kp)) {
      fail("--servo-kp", "must be positive in closed loop, got " + format_double(servo_kp));
    }
    if (!(servo_kd >= 0.0) || !std::isfinite(servo_kd)) {
      fail("--servo-kd", "must not be negative, got " + format_double(servo_kd));
    }
  }
  if (std::isnan(output_snr_db) || output_snr_db == -std::numeric_limits<double>::infinity()) {
    fail("--noise-snr-db", "must be a number of dB");
  }
  if (std::isnan(input_snr_db) || input_snr_db == -std::numeric_limits<double>::infinity()) {
    fail("--input-noise-snr-db", "must be a number of dB");
  }
  if (encoder_counts < 0) {
    fail("--encoder-counts", "must not be negative, got " + std::to_string(encoder_counts));
  }
  if (block_samples == 0) throw std::invalid_argument("RunOptions: block_samples must be > 0");
}

namespace {

/// |motor angle| or |velocity| beyond this in closed loop: the loop diverged.
constexpr double kDivergence = 1e12;

constexpr std::array<Signal, 4> kLogOrder = {Signal::acc_m, Signal::pos_m, Signal::vel_m,
                                             Signal::pos_l};

void check_plant(const Plant& plant, const RunOptions& options) {
  if (options.encoder_counts > 0 && !plant.provides(Signal::pos_m)) {
    throw InputError("", 0, "--encoder-counts", "the plant does not output pos_m");
  }
  if (options.closed_loop && (!plant.provides(Signal::pos_m) || !plant.provides(Signal::vel_m))) {
    throw InputError("", 0, "--closed-loop", "the servo needs pos_m and vel_m from the plant");
  }
}

/// The whole run's output storage, one column per signal the plant provides, and its blocks.
class Outputs {
 public:
  Outputs(const Plant& plant, std::size_t n) {
    for (const Signal s : kAllSignals) {
      if (!plant.provides(s)) continue;
      auto& v = y[static_cast<std::size_t>(s)];
      v.resize(n);
      switch (s) {
        case Signal::pos_m:
          whole.pos_m = v;
          break;
        case Signal::vel_m:
          whole.vel_m = v;
          break;
        case Signal::acc_m:
          whole.acc_m = v;
          break;
        case Signal::pos_l:
          whole.pos_l = v;
          break;
      }
    }
  }
  Outputs(const Outputs&) = delete;
  Outputs& operator=(const Outputs&) = delete;

  /// Samples [from, from + count) of every column.
  OutputBlock slice(std::size_t from, std::size_t count) const {
    auto part = [&](std::span<double> s) { return s.empty() ? s : s.subspan(from, count); };
    return OutputBlock{part(whole.pos_m), part(whole.vel_m), part(whole.acc_m), part(whole.pos_l)};
  }

  std::array<std::vector<double>, kAllSignals.size()> y;
  OutputBlock whole;
};

/// The excitation is the torque: the plant steps block by block.
void run_open_loop(Plant& plant, std::span<const double> tau, const Outputs& out,
                   std::size_t block_samples) {
  for (std::size_t k = 0; k < tau.size(); k += block_samples) {
    const std::size_t count = std::min(block_samples, tau.size() - k);
    plant.step(tau.subspan(k, count), out.slice(k, count));
  }
}

/// The PD servo closes the loop sample by sample around the plant, the excitation injected
/// at the reference or added to the torque; writes the torque into `tau`. Returns the sample
/// at which the loop diverged, if it did.
std::optional<std::size_t> run_closed_loop(Plant& plant, std::span<const double> excitation,
                                           std::span<double> tau, const Outputs& out,
                                           const RunOptions& options) {
  const bool at_reference = options.inject == Injection::reference;
  double pos = 0.0, vel = 0.0;  // the previous sample's measurement; at rest before t_0
  for (std::size_t k = 0; k < excitation.size(); ++k) {
    const double ref = at_reference ? excitation[k] : 0.0;
    tau[k] = options.servo_kp * (ref - pos) - options.servo_kd * vel +
             (at_reference ? 0.0 : excitation[k]);
    plant.step(std::span<const double>(tau).subspan(k, 1), out.slice(k, 1));
    pos = out.whole.pos_m[k];
    vel = out.whole.vel_m[k];
    if (!(std::abs(pos) < kDivergence) || !(std::abs(vel) < kDivergence)) return k;
  }
  return std::nullopt;
}

/// The encoder's quantised angle and the velocity and acceleration from it, in place of the
/// exact ones the plant provides.
void apply_encoder(std::array<std::vector<double>, kAllSignals.size()>& y, long counts, double fs) {
  EncoderSignals enc = encoder(y[static_cast<std::size_t>(Signal::pos_m)], counts, fs);
  y[static_cast<std::size_t>(Signal::pos_m)] = std::move(enc.pos);
  if (!y[static_cast<std::size_t>(Signal::vel_m)].empty()) {
    y[static_cast<std::size_t>(Signal::vel_m)] = std::move(enc.vel);
  }
  if (!y[static_cast<std::size_t>(Signal::acc_m)].empty()) {
    y[static_cast<std::size_t>(Signal::acc_m)] = std::move(enc.acc);
  }
}

/// The log of a run (docs/FORMATS.md §1): t, tau_m, the plant's outputs (encoder and noise
/// applied; one noise channel per column, seeded in column order), and ref in closed loop.
TimeLog make_log(std::vector<double> tau, Outputs& out, std::span<const double> excitation,
                 double fs, const RunOptions& options) {
  TimeLog log;
  log.set_meta("sample_rate_hz", format_double(fs));
  if (options.closed_loop) log.set_meta("injection", std::string(to_string(options.inject)));
  const std::size_t n = tau.size();
  std::vector<double> t(n);
  for (std::size_t k = 0; k < n; ++k) t[k] = static_cast<double>(k) / fs;
  log.add_column("t", std::move(t));

  std::uint64_t channel = 0;
  if (std::isfinite(options.input_snr_db))
    add_noise(tau, options.input_snr_db, options.seed + channel);
  ++channel;
  log.add_column("tau_m", std::move(tau));

  if (options.encoder_counts > 0) apply_encoder(out.y, options.encoder_counts, fs);
  for (const Signal s : kLogOrder) {
    auto& v = out.y[static_cast<std::size_t>(s)];
    if (v.empty()) continue;
    if (std::isfinite(options.output_snr_db))
      add_noise(v, options.output_snr_db, options.seed + channel);
    ++channel;
    log.add_column(std::string(to_string(s)), std::move(v));
  }
  if (options.closed_loop) {
    log.add_column("ref", std::vector<double>(excitation.begin(), excitation.end()));
  }
  return log;
}

}  // namespace

RunResult run_experiment(Plant& plant, std::span<const double> excitation,
                         const RunOptions& options) {
  options.validate();
  check_plant(plant, options);
  const double fs = plant.sample_rate_hz();
  std::vector<double> tau(excitation.size());
  Outputs out(plant, excitation.size());
  plant.reset();
  if (!options.closed_loop) {
    std::copy(excitation.begin(), excitation.end(), tau.begin());
    run_open_loop(plant, tau, out, options.block_samples);
  } else if (const auto k = run_closed_loop(plant, excitation, tau, out, options)) {
    RunResult failed;
    failed.status = RunResult::Status::unstable;
    failed.message = "the closed loop diverged: motor angle or velocity beyond 1e12 at t = " +
                     format_double(static_cast<double>(*k) / fs) + " s";
    return failed;
  }
  RunResult result;
  result.log = make_log(std::move(tau), out, excitation, fs, options);
  return result;
}

}  // namespace frf
