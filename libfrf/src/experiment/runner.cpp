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
#include "frf/drive.hpp"
#include "frf/error.hpp"
#include "frf/sensor.hpp"

namespace frf {

constexpr frfkit::EnumNames<Injection, 2> kInjectionNames{
    {{{Injection::torque, "torque"}, {Injection::reference, "reference"}}}};

std::string_view to_string(Injection i) { return kInjectionNames.name(i); }

std::optional<Injection> injection_from_string(std::string_view name) {
  return kInjectionNames.value(name);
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
  if (options.link_encoder_counts > 0 && !plant.provides(Signal::pos_l)) {
    throw InputError("", 0, "--link-encoder-counts", "the plant does not output pos_l");
  }
  if (options.velocity_filter_hz > 0.0 && !plant.provides(Signal::vel_m)) {
    throw InputError("", 0, "--velocity-filter-hz", "the plant does not output vel_m");
  }
  if (options.velocity_filter_hz >= plant.sample_rate_hz() / 2.0) {
    throw InputError("", 0, "--velocity-filter-hz",
                     "must be below fs/2 = " + format_double(plant.sample_rate_hz() / 2.0) +
                         " Hz, got " + format_double(options.velocity_filter_hz));
  }
  if (options.voltage_drive && !plant.provides(Signal::vel_m)) {
    throw InputError("", 0, "--voltage-drive", "the back-EMF needs vel_m from the plant");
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

/// What the plant was driven with: the motor torque (the disturbance not included) and, with a
/// voltage drive, the winding current.
struct Drive {
  std::vector<double> tau;
  std::vector<double> current;  // empty without a voltage drive
};

/// What a run feeds in: the excitation (the command) and the process noise w (empty: none).
struct Inputs {
  std::span<const double> excitation;
  std::span<const double> disturbance;
};

/// The excitation is the torque: the plant steps block by block, the disturbance (if any) added.
void run_open_loop(Plant& plant, Inputs in, Drive& d, const Outputs& out,
                   std::size_t block_samples) {
  d.tau.assign(in.excitation.begin(), in.excitation.end());
  std::vector<double> input = d.tau;
  for (std::size_t k = 0; k < in.disturbance.size(); ++k) input[k] += in.disturbance[k];
  const std::span<const double> torque(input);
  for (std::size_t k = 0; k < torque.size(); k += block_samples) {
    const std::size_t count = std::min(block_samples, torque.size() - k);
    plant.step(torque.subspan(k, count), out.slice(k, count));
  }
}

/// The PD servo's torque for sample k from the previous sample's measurement (RunOptions).
double servo_torque(double excitation, double pos, double vel, const RunOptions& options) {
  const bool at_reference = options.inject == Injection::reference;
  const double ref = at_reference ? excitation : 0.0;
  return options.servo_kp * (ref - pos) - options.servo_kd * vel +
         (at_reference ? 0.0 : excitation);
}

/// Sample by sample, for the servo (closed loop) or the voltage drive (docs/MATH.md §6.4): the
/// command (servo torque, or the excitation) becomes the torque, or with a drive the voltage,
/// whose current's torque K i_k the plant gets; the disturbance is added at the plant input.
/// Returns the sample at which the loop diverged, if it did.
std::optional<std::size_t> run_by_sample(Plant& plant, Inputs in, Drive& d, const Outputs& out,
                                         const RunOptions& options) {
  std::optional<VoltageDriveModel> drive;
  if (options.voltage_drive) {
    drive.emplace(*options.voltage_drive, plant.sample_rate_hz());
    d.current.assign(in.excitation.size(), 0.0);
  }
  d.tau.assign(in.excitation.size(), 0.0);
  double pos = 0.0, vel = 0.0;  // the previous sample's measurement; at rest before t_0
  for (std::size_t k = 0; k < in.excitation.size(); ++k) {
    const double command =
        options.closed_loop ? servo_torque(in.excitation[k], pos, vel, options) : in.excitation[k];
    d.tau[k] = command;
    if (drive) {
      d.current[k] = drive->current();
      d.tau[k] = drive->torque();
    }
    const double input = d.tau[k] + (in.disturbance.empty() ? 0.0 : in.disturbance[k]);
    plant.step(std::span<const double>(&input, 1), out.slice(k, 1));
    pos = out.whole.pos_m.empty() ? 0.0 : out.whole.pos_m[k];
    vel = out.whole.vel_m[k];
    if (drive) drive->advance(command, vel);
    if (!(std::abs(pos) < kDivergence) || !(std::abs(vel) < kDivergence)) return k;
  }
  return std::nullopt;
}

/// Runs the plant from rest; returns the sample at which a loop diverged, if one did.
std::optional<std::size_t> drive_plant(Plant& plant, Inputs in, Drive& d, const Outputs& out,
                                       const RunOptions& options) {
  plant.reset();
  if (!options.closed_loop && !options.voltage_drive) {
    run_open_loop(plant, in, d, out, options.block_samples);
    return std::nullopt;
  }
  return run_by_sample(plant, in, d, out, options);
}

/// The process noise w (docs/MATH.md §6.4): white Gaussian at process_snr_db relative to the
/// plant's input torque in the same run without it; empty when there is none.
std::vector<double> process_disturbance(Plant& plant, std::span<const double> excitation,
                                        const RunOptions& options) {
  if (!std::isfinite(options.process_snr_db)) return {};
  Drive quiet;
  if (!options.closed_loop && !options.voltage_drive) {
    quiet.tau.assign(excitation.begin(), excitation.end());
  } else {
    const Outputs scratch(plant, excitation.size());
    drive_plant(plant, {excitation, {}}, quiet, scratch, options);
  }
  std::vector<double> w = quiet.tau;
  add_noise(w, options.process_snr_db, options.seed + kProcessNoiseSeedOffset);
  for (std::size_t k = 0; k < w.size(); ++k) w[k] -= quiet.tau[k];
  return w;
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

/// The sensor models but noise, in their order: the encoders, then the velocity filter.
void apply_sensors(std::array<std::vector<double>, kAllSignals.size()>& y,
                   const RunOptions& options, double fs) {
  if (options.encoder_counts > 0) apply_encoder(y, options.encoder_counts, fs);
  if (options.link_encoder_counts > 0) {
    auto& pos_l = y[static_cast<std::size_t>(Signal::pos_l)];
    pos_l = encoder(pos_l, options.link_encoder_counts, fs).pos;
  }
  if (options.velocity_filter_hz > 0.0) {
    auto& vel_m = y[static_cast<std::size_t>(Signal::vel_m)];
    vel_m = low_pass(vel_m, options.velocity_filter_hz, fs);
  }
}

/// Metadata and the columns t and the logged input: tau_m, or with a voltage drive u and i_m
/// (input noise on the torque or the current, noise channel 0).
void log_input(TimeLog& log, Drive& d, std::span<const double> excitation, double fs,
               const RunOptions& options) {
  log.set_meta("sample_rate_hz", format_double(fs));
  if (options.closed_loop) log.set_meta("injection", std::string(to_string(options.inject)));
  const std::size_t n = excitation.size();
  std::vector<double> t(n);
  for (std::size_t k = 0; k < n; ++k) t[k] = static_cast<double>(k) / fs;
  log.add_column("t", std::move(t));

  const bool voltage = options.voltage_drive.has_value();
  std::vector<double>& input = voltage ? d.current : d.tau;
  if (std::isfinite(options.input_snr_db)) add_noise(input, options.input_snr_db, options.seed);
  if (!voltage) {
    log.add_column("tau_m", std::move(input));
    return;
  }
  const VoltageDrive& v = *options.voltage_drive;
  log.set_meta("drive", "voltage R=" + format_double(v.resistance_ohm) +
                            " L=" + format_double(v.inductance_h) +
                            " K=" + format_double(v.motor_constant));
  log.add_column("u", std::vector<double>(excitation.begin(), excitation.end()));
  log.add_column("i_m", std::move(input));
}

/// The log of a run (docs/FORMATS.md §1): t, the input, the plant's outputs (sensor models and
/// noise applied; one noise channel per column, seeded in column order), and ref in closed loop.
TimeLog make_log(Drive& d, Outputs& out, std::span<const double> excitation, double fs,
                 const RunOptions& options) {
  TimeLog log;
  log_input(log, d, excitation, fs, options);
  apply_sensors(out.y, options, fs);
  std::uint64_t channel = 1;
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
  const std::vector<double> disturbance = process_disturbance(plant, excitation, options);
  Drive d;
  Outputs out(plant, excitation.size());
  if (const auto k = drive_plant(plant, {excitation, disturbance}, d, out, options)) {
    RunResult failed;
    failed.status = RunResult::Status::unstable;
    failed.message = std::string(options.closed_loop ? "the closed loop" : "the voltage drive") +
                     " diverged: motor angle or velocity beyond 1e12 at t = " +
                     format_double(static_cast<double>(*k) / fs) + " s";
    return failed;
  }
  RunResult result;
  result.log = make_log(d, out, excitation, fs, options);
  return result;
}

}  // namespace frf
