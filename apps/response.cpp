// SPDX-License-Identifier: GPL-3.0-or-later
// `frfkit response`: a plant's exact FRF, continuous or sampled-data (docs/FORMATS.md §5,
// docs/MATH.md §6).
#include <filesystem>
#include <memory>
#include <sstream>

#include "cli.hpp"
#include "frf/error.hpp"
#include "frf/exact_frf.hpp"
#include "frf/frf.hpp"
#include "frf/model_file.hpp"

namespace frfkit::cli {

Command add_response(CLI::App& root) {
  struct Flags {
    std::string plant;
    double f0_hz = 0.1;
    double f1_hz = 100.0;
    int points = 1000;
    std::string output_signal = "acc_m";
    double sample_rate_hz = 0.0;  // 0: the continuous G(jω)
    std::string hold = "zoh";
    std::string output;
  };
  auto flags = std::make_shared<Flags>();
  CLI::App* app = root.add_subcommand("response", "Write a plant's exact frequency response");
  app->add_option("--plant", flags->plant, "Plant model file (docs/FORMATS.md §4)")->required();
  app->add_option("--f0", flags->f0_hz, "Lowest frequency [Hz]")->capture_default_str();
  app->add_option("--f1", flags->f1_hz, "Highest frequency [Hz]")->capture_default_str();
  app->add_option("--points", flags->points, "Log-spaced lines")->capture_default_str();
  app->add_option("--output", flags->output_signal, "Output signal (input is tau_m)")
      ->check(CLI::IsMember({"acc_m", "vel_m", "pos_m", "pos_l"}))
      ->capture_default_str();
  app->add_option("--fs", flags->sample_rate_hz,
                  "Sample rate [Hz]: the sampled-data response with --hold");
  app->add_option("--hold", flags->hold, "Hold of the sampled-data response")
      ->check(CLI::IsMember({"zoh", "foh"}))
      ->capture_default_str();
  add_output_option(*app, flags->output, "Output FRF (docs/FORMATS.md §2), - for stdout");
  auto json = add_json_flag(*app);
  return {app,
          [flags, json] {
            const Flags& f = *flags;
            check_output(f.output, *json);
            frf::ExactFrfOptions o;
            o.f0_hz = f.f0_hz;
            o.f1_hz = f.f1_hz;
            o.points = f.points < 0 ? 0 : static_cast<std::size_t>(f.points);
            o.output = *frf::signal_from_string(f.output_signal);
            o.sample_rate_hz = f.sample_rate_hz;
            o.hold = *frf::hold_from_string(f.hold);
            o.validate();
            const bool sampled = f.sample_rate_hz != 0.0;
            const frf::PlantModel pm = frf::read_plant_model(f.plant);
            frf::Frf out_frf = frf::exact_frf(pm.system, o);
            const std::string plant_name =
                std::filesystem::path(f.plant).stem().string() + " " + pm.model;
            out_frf.set_meta("input", "tau_m");
            out_frf.set_meta("output", f.output_signal);
            out_frf.set_meta("estimator", "exact");
            out_frf.set_meta("plant", plant_name);
            if (sampled) {
              out_frf.set_meta("sample_rate_hz", frf::format_double(f.sample_rate_hz));
              out_frf.set_meta("hold", f.hold);
            }
            frf::write_frf(f.output, out_frf);

            Outcome out;
            out.summary = {{"command", "response"},
                           {"plant", plant_name},
                           {"output_signal", f.output_signal},
                           {"points", f.points},
                           {"band_hz", {f.f0_hz, f.f1_hz}},
                           {"output", f.output},
                           {"status", "ok"}};
            if (sampled) {
              out.summary["sample_rate_hz"] = f.sample_rate_hz;
              out.summary["hold"] = f.hold;
            }
            std::ostringstream human;
            human << "frfkit response: " << plant_name << ", tau_m -> " << f.output_signal << ", "
                  << f.points << " lines " << frf::format_double(f.f0_hz) << "-"
                  << frf::format_double(f.f1_hz) << " Hz, "
                  << (sampled
                          ? "sampled at " + frf::format_double(f.sample_rate_hz) + " Hz, " + f.hold
                          : std::string("continuous"))
                  << " -> " << (f.output == "-" ? "stdout" : f.output) << "\n";
            out.human = human.str();
            return out;
          },
          json};
}

}  // namespace frfkit::cli
