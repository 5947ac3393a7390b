// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once

#include <memory>
#include <span>
#include <string>
#include <vector>

#include "frf/plant.hpp"
#include "frf/signal.hpp"

namespace frf {

/// A plant that is another program, driven over the line protocol of docs/FORMATS.md §9.
///
/// The constructor runs `/bin/sh -c COMMAND` in a process group of its own, with its
/// stdin and stdout connected to frfkit (stderr is inherited), writes the header line
/// `frfkit.plant/1 <sample_rate_hz>` and reads one line naming the plant's outputs,
/// space separated (`acc_m pos_m vel_m pos_l`): known Signal names, at least one, none
/// twice. step() then writes `t_k tau_k` for each sample k (t_k = k / sample_rate_hz,
/// shortest round-trip text as frf::format_double, one line per sample) and reads one
/// line back per sample with one finite number per named output, in that order, with
/// the alignment of docs/FORMATS.md §1. The requests of a block are written ahead of the
/// answers as far as the pipes take them; a plant that reads one line and answers one
/// line in lockstep is what the protocol asks for.
///
/// Errors in what the plant writes are frf::InputError with file "plant command
/// 'COMMAND'", the 1-based line of the plant's output (the outputs line is 1, the answer to
/// sample k is line k + 2), field `outputs` or the output's name, and the reason:
///
///     plant command './plant':7: outputs: expected 4 fields, got 3: '1 2 3'
///     plant command './plant':5: pos_m: 'abc' is not a number
///     plant command './plant':6: outputs: the plant exited before answering (exit status 3)
///     plant command './plant':4: outputs: no answer within 10 s
///
/// After such an error the plant process is stopped and step() throws std::logic_error
/// until reset() starts it again. Failing to create pipes or to spawn /bin/sh throws
/// std::system_error. SIGPIPE is blocked in the calling thread while frfkit writes to the
/// plant, so a plant that has gone away is an error, never a signal that kills frfkit.
///
/// Cost per sample: two short lines through pipes; in steady state no allocation.
///
/// ```cpp
/// frf::ExternalPlant plant("python3 my_plant.py", {.sample_rate_hz = 1000});
/// const std::vector<double> tau = frf::chirp({}, 1000.0);
/// std::vector<double> acc(tau.size());
/// frf::OutputBlock out;
/// out.acc_m = acc;
/// plant.step(tau, out);
/// ```
class ExternalPlant final : public Plant {
 public:
  struct Options {
    double sample_rate_hz = 1000.0;  ///< [Hz], > 0 and finite; sent in the header line
    double timeout_s = 10.0;  ///< [s], > 0 and finite; the longest wait for one line of the plant
  };

  /// Starts the command and reads its outputs line. Throws std::invalid_argument for
  /// options out of range, frf::InputError when the plant does not name its outputs.
  ExternalPlant(std::string command, const Options& options);
  /// Closes the plant's pipes and waits for it to exit; after a grace period of 1 s its
  /// process group (the shell and what it started) gets SIGTERM, 1 s later SIGKILL.
  ~ExternalPlant() override;

  ExternalPlant(const ExternalPlant&) = delete;
  ExternalPlant& operator=(const ExternalPlant&) = delete;

  /// The outputs the plant named, in its order.
  std::vector<Signal> outputs() const override;
  double sample_rate_hz() const override;
  const std::string& command() const;

  /// Stops the plant as the destructor does and starts the command again (back to t_0 = 0).
  /// Throws as the constructor does, and frf::InputError when the restarted plant names
  /// other outputs than before.
  void reset() override;

  /// Sends tau.size() samples and writes the answers into the non-empty spans of `out`.
  /// Throws std::invalid_argument for a non-finite torque or a span whose size is not
  /// tau.size(), std::logic_error for a span of a signal the plant does not name or after
  /// a failure, frf::InputError for a bad answer (see above).
  void step(std::span<const double> tau, const OutputBlock& out) override;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace frf
