// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once

#include <cstdint>
#include <limits>
#include <optional>
#include <span>
#include <string>
#include <string_view>

#include "frf/drive.hpp"
#include "frf/plant.hpp"
#include "frf/time_log.hpp"

namespace frf {

/// Where a closed-loop experiment adds its excitation.
enum class Injection {
  torque,     ///< added to the servo's torque (N·m)
  reference,  ///< is the servo's position reference (rad)
};

std::string_view to_string(Injection i);
std::optional<Injection> injection_from_string(std::string_view name);

/// A chirp experiment as a robot controller runs and logs it.
struct RunOptions {
  /// Closed loop: a weak PD position servo on the motor angle,
  /// tau_k = k_p (ref_k − pos_m,k−1) − k_d vel_m,k−1 (+ the excitation with torque injection),
  /// acting on the measurement of the previous sample (one sample of computation delay,
  /// which keeps it causal for any Plant, the external ones included).
  bool closed_loop = false;
  Injection inject = Injection::torque;
  double servo_kp = 0.0;  ///< [N·m/rad], > 0 in closed loop
  double servo_kd = 0.0;  ///< [N·m·s/rad], ≥ 0

  /// Sensor models, applied to the logged channels (the servo sees the plant's own outputs).
  /// SNR in dB as docs/MATH.md §6 defines it; +inf means no noise.
  double output_snr_db = std::numeric_limits<double>::infinity();  ///< every output channel
  double input_snr_db = std::numeric_limits<double>::infinity();   ///< the logged torque
  std::uint64_t seed = 1;  ///< noise seed; channel i uses seed + i
  /// Motor encoder counts per revolution (0: none). pos_m is quantised and vel_m, acc_m
  /// are derived from it by central differences (encoder() in sensor.hpp).
  long encoder_counts = 0;

  /// Link-side encoder counts per revolution (0: none): pos_l is quantised as encoder() does.
  long link_encoder_counts = 0;
  /// The logged vel_m passes a first-order low-pass with −3 dB at this frequency [Hz]
  /// (low_pass() in sensor.hpp, docs/MATH.md §6.4), as a drive logs its filtered speed; 0: none.
  /// The servo and the other channels see the unfiltered signals. Below fs/2.
  double velocity_filter_hz = 0.0;

  /// A voltage-commanded motor (docs/MATH.md §6.4): the excitation is the winding voltage u [V],
  /// the plant gets the torque K i_k, to be taken with a first-order hold (the current is
  /// continuous), and the log holds u and the current i_m in place of tau_m. Open loop only.
  /// The plant must output vel_m (the back-EMF).
  std::optional<VoltageDrive> voltage_drive;

  /// Process noise (docs/MATH.md §6.4): a white Gaussian torque disturbance w added at the plant
  /// input after the logged torque (so not in the log), at this SNR [dB] relative to the rms of
  /// the plant's input torque in the same run without it (the excitation in open loop; a
  /// disturbance-free run first in closed loop or with a voltage drive); seeded with
  /// seed + kProcessNoiseSeedOffset. +inf: none.
  double process_snr_db = std::numeric_limits<double>::infinity();

  /// Samples per Plant::step() call.
  std::size_t block_samples = 4096;

  /// Throws InputError naming the flag (--servo-kp, --noise-snr-db, …) that breaks a rule.
  void validate() const;
};

/// The process noise's seed is RunOptions::seed plus this, apart from the channels' seed + i.
inline constexpr std::uint64_t kProcessNoiseSeedOffset = 1000;

/// What a run ended with: `ok`, or `unstable` when the closed loop diverged (a plant
/// output not finite or beyond 1e12); then the log is empty and `message` says where.
struct RunResult {
  enum class Status { ok, unstable };
  Status status = Status::ok;
  std::string message;
  TimeLog log;
};

/// Runs `excitation` (one value per sample, at the plant's rate) through the plant and
/// logs it as docs/FORMATS.md §1: columns t, tau_m (with a voltage drive u and i_m instead), then
/// the plant's signals in the order acc_m, pos_m, vel_m, pos_l (those it provides) and, in closed
/// loop, `ref` (the excitation: the position reference, or the injected torque); metadata
/// sample_rate_hz, in closed loop injection, with a voltage drive `drive`. The caller adds plant,
/// excitation and hold. The sensor models apply in the order encoders, velocity filter, noise.
RunResult run_experiment(Plant& plant, std::span<const double> excitation,
                         const RunOptions& options);

}  // namespace frf
