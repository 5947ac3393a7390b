// SPDX-License-Identifier: GPL-3.0-or-later
#include "excitation_flags.hpp"

#include <filesystem>

#include "frf/error.hpp"
#include "frf/excitation.hpp"
#include "frf/time_log.hpp"

namespace frfkit::cli {

void add_excitation_flags(CLI::App& app, ExcitationFlags& flags) {
  app.add_option("--excitation", flags.kind, "Excitation signal")
      ->check(CLI::IsMember({"chirp", "multisine"}))
      ->capture_default_str();
  app.add_option("--sweep", flags.sweep, "Chirp frequency law")
      ->check(CLI::IsMember({"linear", "log"}))
      ->capture_default_str();
  app.add_option("--f0", flags.f0_hz, "Start (lowest) frequency [Hz]")->capture_default_str();
  app.add_option("--f1", flags.f1_hz, "End (highest) frequency [Hz], below fs/2")
      ->capture_default_str();
  app.add_option("--duration", flags.duration_s, "Sweep time, or multisine period [s]")
      ->capture_default_str();
  app.add_option("--fs", flags.sample_rate_hz, "Sample rate [Hz]")->capture_default_str();
  app.add_option("--amplitude", flags.amplitude,
                 "Peak excitation [N·m], or [rad] when injected at the reference")
      ->capture_default_str();
  app.add_option("--fade", flags.fade_s, "Raised-cosine fade in and out of a chirp [s]")
      ->capture_default_str();
  app.add_flag("--odd-lines", flags.odd_lines,
               "Multisine: excite the odd lines only (the even ones show noise and distortion)");
  app.add_option("--periods", flags.periods,
                 "Play the sweep, multisine or file this many times in a row (periodic excitation)")
      ->capture_default_str();
  app.add_option("--excitation-file", flags.file,
                 "Play back the tau_m column of a log (docs/FORMATS.md §1) at its own sample rate, "
                 "e.g. one written by `frfkit excite` or a controller");
}

namespace {

/// The excitation of one period, as the flags ask for.
Excitation one_period(const ExcitationFlags& flags) {
  if (!flags.file.empty()) {
    const frf::TimeLog log = frf::read_log(flags.file);
    if (!log.has("tau_m"))
      throw frf::InputError(flags.file, 0, "tau_m", "the log has no tau_m column");
    // The stated rate, else the mean step of t (read_log has checked that one of them is there).
    double fs = 0.0;
    if (const auto rate = frf::meta_number(log.metadata, "sample_rate_hz")) {
      fs = *rate;
    } else {
      const auto& t = log.column("t");
      fs = t.size() > 1 ? static_cast<double>(t.size() - 1) / (t.back() - t.front()) : 0.0;
    }
    if (!(fs > 0.0)) throw frf::InputError(flags.file, 0, "t", "needs at least two samples");
    const std::string name = std::filesystem::path(flags.file).filename().string();
    const auto original = log.meta("excitation");
    return {log.column("tau_m"),
            "file " + name + (original ? " (" + *original + ")" : std::string()), fs};
  }
  if (flags.kind == "multisine") {
    frf::MultisineOptions o;
    o.f0_hz = flags.f0_hz;
    o.f1_hz = flags.f1_hz;
    o.duration_s = flags.duration_s;
    o.amplitude = flags.amplitude;
    o.odd_lines = flags.odd_lines;
    o.validate(flags.sample_rate_hz);
    return {frf::multisine(o, flags.sample_rate_hz), frf::describe(o, flags.sample_rate_hz),
            flags.sample_rate_hz};
  }
  frf::ChirpOptions o;
  o.sweep = *frf::sweep_from_string(flags.sweep);
  o.f0_hz = flags.f0_hz;
  o.f1_hz = flags.f1_hz;
  o.duration_s = flags.duration_s;
  o.amplitude = flags.amplitude;
  o.fade_s = flags.fade_s;
  o.validate(flags.sample_rate_hz);
  return {frf::chirp(o, flags.sample_rate_hz), frf::describe(o), flags.sample_rate_hz};
}

}  // namespace

Excitation make_excitation(const ExcitationFlags& flags) {
  if (flags.odd_lines && flags.kind != "multisine") {
    throw frf::InputError("", 0, "--odd-lines", "needs --excitation multisine");
  }
  Excitation e = one_period(flags);
  if (flags.periods != 1) {
    e.samples = frf::repeat_periods(e.samples, flags.periods);
    e.description += " periods=" + std::to_string(flags.periods);
  }
  return e;
}

}  // namespace frfkit::cli
