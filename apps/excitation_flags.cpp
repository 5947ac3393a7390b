// SPDX-License-Identifier: GPL-3.0-or-later
#include "excitation_flags.hpp"

#include "frf/excitation.hpp"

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
}

Excitation make_excitation(const ExcitationFlags& flags) {
  if (flags.kind == "multisine") {
    frf::MultisineOptions o;
    o.f0_hz = flags.f0_hz;
    o.f1_hz = flags.f1_hz;
    o.duration_s = flags.duration_s;
    o.amplitude = flags.amplitude;
    o.validate(flags.sample_rate_hz);
    return {frf::multisine(o, flags.sample_rate_hz), frf::describe(o, flags.sample_rate_hz)};
  }
  frf::ChirpOptions o;
  o.sweep = *frf::sweep_from_string(flags.sweep);
  o.f0_hz = flags.f0_hz;
  o.f1_hz = flags.f1_hz;
  o.duration_s = flags.duration_s;
  o.amplitude = flags.amplitude;
  o.fade_s = flags.fade_s;
  o.validate(flags.sample_rate_hz);
  return {frf::chirp(o, flags.sample_rate_hz), frf::describe(o)};
}

}  // namespace frfkit::cli
