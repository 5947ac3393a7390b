// SPDX-License-Identifier: GPL-3.0-or-later
// `frfkit excite`: the excitation alone, for playback on a real controller (docs/FORMATS.md §5).
#include <memory>
#include <sstream>

#include "cli.hpp"
#include "excitation_flags.hpp"
#include "frf/error.hpp"
#include "frf/time_log.hpp"

namespace frfkit::cli {

Command add_excite(CLI::App& root) {
  struct Flags {
    ExcitationFlags excitation;
    std::string output;
  };
  auto flags = std::make_shared<Flags>();
  CLI::App* app = root.add_subcommand("excite", "Write the excitation alone (t, tau_m) as CSV");
  add_excitation_flags(*app, flags->excitation);
  add_output_option(*app, flags->output, "Output CSV (docs/FORMATS.md §1), - for stdout", true);
  auto json = add_json_flag(*app);
  return {app,
          [flags, json] {
            if (flags->output.empty()) {
              throw frf::InputError("", 0, "-o", "an output file is required");
            }
            if (*json && flags->output == "-") {
              throw frf::InputError("", 0, "--json", "cannot be used with -o -");
            }
            const Excitation exc = make_excitation(flags->excitation);
            const double fs = exc.sample_rate_hz;
            frf::TimeLog log;
            log.set_meta("sample_rate_hz", frf::format_double(fs));
            log.set_meta("excitation", exc.description);
            std::vector<double> t(exc.samples.size());
            for (std::size_t k = 0; k < t.size(); ++k) t[k] = static_cast<double>(k) / fs;
            log.add_column("t", std::move(t));
            log.add_column("tau_m", exc.samples);
            frf::write_log(flags->output, log);
            Outcome out;
            out.summary = {{"command", "excite"},     {"excitation", exc.description},
                           {"sample_rate_hz", fs},    {"samples", exc.samples.size()},
                           {"output", flags->output}, {"status", "ok"}};
            std::ostringstream human;
            human << "frfkit excite: " << exc.description << "\n  " << exc.samples.size()
                  << " samples at " << frf::format_double(fs) << " Hz -> "
                  << (flags->output == "-" ? "stdout" : flags->output) << "\n";
            out.human = human.str();
            return out;
          },
          json};
}

}  // namespace frfkit::cli
