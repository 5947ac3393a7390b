// SPDX-License-Identifier: GPL-3.0-or-later
// `frfkit response`: a plant's exact FRF, continuous or sampled-data (docs/FORMATS.md §5,
// docs/MATH.md §6).
#include <cmath>
#include <filesystem>
#include <memory>
#include <numbers>
#include <sstream>

#include "cli.hpp"
#include "frf/chain.hpp"
#include "frf/error.hpp"
#include "frf/frf.hpp"
#include "frf/plant_model.hpp"
#include "frf/state_space.hpp"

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
  app->add_option("-o,--output-file", flags->output,
                  "Output FRF (docs/FORMATS.md §2), - for stdout");
  auto json = add_json_flag(*app);
  return {
      app,
      [flags, json] {
        using frf::InputError;
        const Flags& f = *flags;
        if (f.output.empty()) throw InputError("", 0, "-o", "an output file is required");
        if (*json && f.output == "-") {
          throw InputError("", 0, "--json", "cannot be used with -o -");
        }
        if (!(f.f0_hz > 0.0)) {
          throw InputError("", 0, "--f0", "must be positive, got " + frf::format_double(f.f0_hz));
        }
        if (!(f.f1_hz > f.f0_hz) || !std::isfinite(f.f1_hz)) {
          throw InputError("", 0, "--f1",
                           "must be above --f0 (" + frf::format_double(f.f0_hz) + " Hz), got " +
                               frf::format_double(f.f1_hz));
        }
        if (f.points < 2) throw InputError("", 0, "--points", "must be at least 2");
        const bool sampled = f.sample_rate_hz != 0.0;
        if (sampled && !(f.sample_rate_hz > 0.0 && std::isfinite(f.sample_rate_hz))) {
          throw InputError("", 0, "--fs", "must be positive");
        }
        if (sampled && !(f.f1_hz < f.sample_rate_hz / 2)) {
          throw InputError("", 0, "--f1",
                           "must be below the Nyquist frequency " +
                               frf::format_double(f.sample_rate_hz / 2) + " Hz, got " +
                               frf::format_double(f.f1_hz));
        }
        const frf::PlantModel pm = frf::read_plant_model(f.plant);
        const frf::StateSpace& sys = pm.system;
        const auto signal = *frf::signal_from_string(f.output_signal);
        Eigen::Index row = 0;
        while (frf::kChainOutputs[static_cast<std::size_t>(row)] != signal) ++row;

        std::vector<double> freq(static_cast<std::size_t>(f.points));
        std::vector<double> omega(freq.size());
        for (std::size_t i = 0; i < freq.size(); ++i) {
          freq[i] = f.f0_hz * std::pow(f.f1_hz / f.f0_hz,
                                       static_cast<double>(i) / static_cast<double>(f.points - 1));
          omega[i] = 2.0 * std::numbers::pi * freq[i];
        }
        const frf::Hold hold = *frf::hold_from_string(f.hold);
        const Eigen::MatrixXcd G =
            sampled
                ? frf::frequency_response(frf::discretise(sys, 1.0 / f.sample_rate_hz, hold), omega)
                : frf::frequency_response(sys, omega);
        frf::Frf out_frf;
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
        out_frf.freq_hz = freq;
        for (Eigen::Index i = 0; i < G.cols(); ++i) out_frf.G.push_back(G(row, i));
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
              << (sampled ? "sampled at " + frf::format_double(f.sample_rate_hz) + " Hz, " + f.hold
                          : std::string("continuous"))
              << " -> " << (f.output == "-" ? "stdout" : f.output) << "\n";
        out.human = human.str();
        return out;
      },
      json};
}

}  // namespace frfkit::cli
