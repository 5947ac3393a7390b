// SPDX-License-Identifier: GPL-3.0-or-later
#include "frf/runner.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

#include "frf/error.hpp"
#include "frf/sensor.hpp"

namespace frf {

std::string_view to_string(Injection i) {
  return i == Injection::reference ? "reference" : "torque";
}

std::optional<Injection> injection_from_string(std::string_view name) {
  if (name == "torque") return Injection::torque;
  if (name == "reference") return Injection::reference;
  return std::nullopt;
}

void RunOptions::validate() const {
  auto fail = [](const char* flag, const std::string& reason) {
    throw InputError("", 0, flag, reason);
  };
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

constexpr double kDivergence = 1e12;

constexpr std::array<Signal, 4> kLogOrder = {Signal::acc_m, Signal::pos_m, Signal::vel_m,
                                             Signal::pos_l};

}  // namespace

RunResult run_experiment(Plant& plant, std::span<const double> excitation,
                         const RunOptions& options) {
  options.validate();
  const std::size_t n = excitation.size();
  const double fs = plant.sample_rate_hz();
  if (options.encoder_counts > 0 && !plant.provides(Signal::pos_m)) {
    throw InputError("", 0, "--encoder-counts", "the plant does not output pos_m");
  }
  if (options.closed_loop && (!plant.provides(Signal::pos_m) || !plant.provides(Signal::vel_m))) {
    throw InputError("", 0, "--closed-loop", "the servo needs pos_m and vel_m from the plant");
  }

  std::vector<double> tau(n);
  std::array<std::vector<double>, kAllSignals.size()> y;
  OutputBlock whole;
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
  auto slice = [&](std::size_t from, std::size_t count) {
    auto part = [&](std::span<double> s) { return s.empty() ? s : s.subspan(from, count); };
    return OutputBlock{part(whole.pos_m), part(whole.vel_m), part(whole.acc_m), part(whole.pos_l)};
  };

  plant.reset();
  if (!options.closed_loop) {
    std::copy(excitation.begin(), excitation.end(), tau.begin());
    for (std::size_t k = 0; k < n; k += options.block_samples) {
      const std::size_t count = std::min(options.block_samples, n - k);
      plant.step(std::span<const double>(tau).subspan(k, count), slice(k, count));
    }
  } else {
    const bool at_reference = options.inject == Injection::reference;
    double pos = 0.0, vel = 0.0;  // the previous sample's measurement; at rest before t_0
    for (std::size_t k = 0; k < n; ++k) {
      const double ref = at_reference ? excitation[k] : 0.0;
      tau[k] = options.servo_kp * (ref - pos) - options.servo_kd * vel +
               (at_reference ? 0.0 : excitation[k]);
      plant.step(std::span<const double>(tau).subspan(k, 1), slice(k, 1));
      pos = whole.pos_m[k];
      vel = whole.vel_m[k];
      if (!(std::abs(pos) < kDivergence) || !(std::abs(vel) < kDivergence)) {
        RunResult failed;
        failed.status = RunResult::Status::unstable;
        failed.message = "the closed loop diverged: motor angle or velocity beyond 1e12 at t = " +
                         format_double(static_cast<double>(k) / fs) + " s";
        return failed;
      }
    }
  }

  RunResult result;
  TimeLog& log = result.log;
  log.set_meta("sample_rate_hz", format_double(fs));
  if (options.closed_loop) log.set_meta("injection", std::string(to_string(options.inject)));

  std::vector<double> t(n);
  for (std::size_t k = 0; k < n; ++k) t[k] = static_cast<double>(k) / fs;
  log.add_column("t", std::move(t));

  std::uint64_t channel = 0;
  std::vector<double> tau_logged = tau;
  if (std::isfinite(options.input_snr_db))
    add_noise(tau_logged, options.input_snr_db, options.seed + channel);
  ++channel;
  log.add_column("tau_m", std::move(tau_logged));

  if (options.encoder_counts > 0) {
    EncoderSignals enc =
        encoder(y[static_cast<std::size_t>(Signal::pos_m)], options.encoder_counts, fs);
    y[static_cast<std::size_t>(Signal::pos_m)] = std::move(enc.pos);
    if (!y[static_cast<std::size_t>(Signal::vel_m)].empty()) {
      y[static_cast<std::size_t>(Signal::vel_m)] = std::move(enc.vel);
    }
    if (!y[static_cast<std::size_t>(Signal::acc_m)].empty()) {
      y[static_cast<std::size_t>(Signal::acc_m)] = std::move(enc.acc);
    }
  }
  for (const Signal s : kLogOrder) {
    auto& v = y[static_cast<std::size_t>(s)];
    if (v.empty()) continue;
    if (std::isfinite(options.output_snr_db))
      add_noise(v, options.output_snr_db, options.seed + channel);
    ++channel;
    log.add_column(std::string(to_string(s)), std::move(v));
  }
  if (options.closed_loop) {
    log.add_column("ref", std::vector<double>(excitation.begin(), excitation.end()));
  }
  return result;
}

}  // namespace frf
