// SPDX-License-Identifier: GPL-3.0-or-later
// `frfkit features`: resonance / anti-resonance pairs of an FRF (docs/FORMATS.md §3, docs/MATH.md
// §7).
#include <memory>
#include <sstream>

#include "cli.hpp"
#include "frf/error.hpp"
#include "frf/features.hpp"
#include "frf/frf.hpp"

namespace frfkit::cli {

Command add_features(CLI::App& root) {
  struct Flags {
    std::string frf;
    std::string band;
    double min_coherence = 0.5;
    std::string out_file;
  };
  auto flags = std::make_shared<Flags>();
  CLI::App* app = root.add_subcommand("features", "Find resonance / anti-resonance pairs");
  app->add_option("FRF", flags->frf, "FRF file (docs/FORMATS.md §2)")->required();
  app->add_option("--band", flags->band, "Band LO:HI [Hz] (default: the whole FRF)");
  app->add_option("--min-coherence", flags->min_coherence, "Lines below it are not used")
      ->capture_default_str();
  add_output_option(*app, flags->out_file, "Output features (docs/FORMATS.md §3), - for stdout",
                    true);
  auto json = add_json_flag(*app);
  return {app,
          [flags, json] {
            const Flags& f = *flags;
            check_output(f.out_file, *json);
            const frf::Frf frf = frf::read_frf(f.frf);
            frf::FeatureOptions o;
            std::tie(o.band_lo_hz, o.band_hi_hz) = frf::parse_band_option(f.band, frf);
            o.min_coherence = f.min_coherence;
            const frf::Features feat = frf::extract_features(frf, o);
            Outcome out;
            out.summary = {{"command", "features"},
                           {"status", std::string(frf::to_string(feat.status))},
                           {"message", feat.message},
                           {"band_hz", {feat.band_lo_hz, feat.band_hi_hz}},
                           {"warnings", feat.warnings}};
            std::ostringstream human;
            if (feat.status != frf::Features::Status::ok) {
              out.exit_code = kExitNumerical;
              human << "frfkit features: " << frf::to_string(feat.status) << ": " << feat.message
                    << "; nothing written\n";
              out.human = human.str();
              return out;
            }
            frf::write_features(f.out_file, feat, frf);
            human << "frfkit features: " << feat.message << "\n  dc_gain "
                  << frf::format_double(feat.dc_gain) << ", hf_gain "
                  << frf::format_double(feat.hf_gain) << " (rad/s²)/(N·m)\n";
            const auto section = [&](const char* what, const frf::Section& s) {
              human << "  " << what << " " << frf::format_double(s.freq_hz) << " Hz, zeta "
                    << frf::format_double(s.zeta) << ", evidence " << frf::format_double(s.evidence)
                    << " (rank " << s.evidence_rank << ")\n";
            };
            for (const auto& p : feat.resonances) section("resonance", p);
            for (const auto& z : feat.anti_resonances) section("anti-resonance", z);
            if (!feat.collocated) human << "  collocated: false\n";
            for (const auto& w : feat.warnings) human << "  warning: " << w << "\n";
            out.summary["dc_gain"] = feat.dc_gain;
            out.summary["hf_gain"] = feat.hf_gain;
            out.summary["pairs"] = feat.resonances.size();
            out.summary["collocated"] = feat.collocated;
            out.summary["output"] = f.out_file;
            out.human = human.str();
            return out;
          },
          json};
}

}  // namespace frfkit::cli
