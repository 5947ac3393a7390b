// SPDX-License-Identifier: GPL-3.0-or-later
// `frfkit estimate`: the FRF of one log, or of several records of one experiment averaged
// (docs/FORMATS.md §2, §5; docs/MATH.md §6).
#include <algorithm>
#include <cmath>
#include <memory>
#include <numbers>
#include <span>
#include <sstream>
#include <stdexcept>

#include "cli.hpp"
#include "common/text.hpp"
#include "estimate.hpp"
#include "frf/error.hpp"
#include "frf/excitation.hpp"
#include "frf/excited_band.hpp"
#include "frf/frf.hpp"
#include "frf/frf_algebra.hpp"
#include "frf/lpm.hpp"
#include "frf/periodic.hpp"
#include "frf/position_output.hpp"
#include "frf/resample.hpp"
#include "frf/time_log.hpp"
#include "frf/welch.hpp"
#include "match/pole_refinement.hpp"

namespace frfkit::cli {
namespace {

using Flags = EstimateFlags;

// One record: input and output in SI, the output the quantity logged (angle, speed or
// acceleration). u, y and r view the columns of `log` (a file's, which the record owns), of the
// caller's arrays (estimate_frf of LogViews, which outlive the estimate) or of `derived`.
struct Record {
  std::shared_ptr<const frf::TimeLog> log;
  std::vector<std::vector<double>> derived;  // a rescaled or differenced column
  std::span<const double> u, y, r;
  double fs = 0.0;
  std::string hold = "zoh";
  // The excited band [Hz]: the excitation metadata's, else read from the input's spectrum
  // (frf::excited_band, docs/MATH.md §6.1); nullopt when neither says.
  std::optional<std::pair<double, double>> band_hz;
  std::string band_source;  // "excitation metadata" or "input spectrum"
  // The excitation's period [samples] when it repeats (docs/MATH.md §6.3): the metadata's, else
  // read from the excitation itself; nullopt when neither finds two whole periods.
  std::optional<std::size_t> period;
  std::string period_source;  // "excitation metadata" or "input"

  // Makes `values` one of the record's own columns and returns its view.
  std::span<const double> own(std::vector<double> values) {
    return derived.emplace_back(std::move(values));
  }

  Record() = default;
  Record(Record&&) = default;
  Record& operator=(Record&&) = default;
  Record(const Record&) = delete;  // a copy would view the original's derived columns
  Record& operator=(const Record&) = delete;
  ~Record() = default;
};

// What reading the logs of one experiment gathers beside the records.
struct LoadNotes {
  std::string output_name;  // the output column, chosen on the first log
  std::string summary;      // extra summary lines (resampling), each "  …\n"
};

// The output column when --output is not given: the acceleration, else the angle (exact
// through (jω)², docs/MATH.md §6), else the speed, which drives often log filtered.
std::string default_output(const LogView& log) {
  for (const char* c : {"acc_m", "pos_m", "vel_m"}) {
    if (log.has(c)) return c;
  }
  return "acc_m";
}

// The excited band of `rec`: the excitation metadata's, else its excitation's (the reference,
// when the log has one, else the input; docs/MATH.md §6.1),
// below Nyquist whatever the metadata says.
void set_excited_band(const frf::Metadata& metadata, Record& rec) {
  rec.band_hz = frf::swept_band(metadata);
  rec.band_source = "excitation metadata";
  if (!rec.band_hz) {
    if (const auto band = frf::excited_band(rec.r.empty() ? rec.u : rec.r, rec.fs, {})) {
      rec.band_hz = std::make_pair(band->lo_hz, band->hi_hz);
      rec.band_source = "input spectrum";
    }
  }
  if (rec.band_hz) {
    rec.band_hz->second = std::min(rec.band_hz->second, std::nextafter(rec.fs / 2.0, 0.0));
  }
}

// The period of `rec`'s excitation (the reference, when the log has one, else the input): the
// --period-samples flag's, else the excitation metadata's, else detect_period's (docs/MATH.md
// §6.3). Looked for only when the estimator may use it (auto or periodic).
void set_period(const frf::Metadata& metadata, const Flags& f, Record& rec) {
  if (f.estimator != "auto" && f.estimator != "periodic") return;
  if (f.period_samples != 0) {
    rec.period = f.period_samples;
    rec.period_source = "--period-samples";
  } else if (const auto stated = frf::stated_period(metadata, rec.fs);
             stated && rec.u.size() / *stated >= 2) {
    rec.period = stated;
    rec.period_source = "excitation metadata";
  } else if (const auto found = frf::detect_period(rec.r.empty() ? rec.u : rec.r)) {
    rec.period = found->samples;
    rec.period_source = rec.r.empty() ? "input" : "reference";
  }
}

// The sample rate of `log` (named `path` in messages): its time column's, else its
// sample_rate_hz; --fs gives the rate of a log that states none, and one that does must agree
// (docs/FORMATS.md §1).
double sample_rate(const LogView& log, const std::string& path, const Flags& f) {
  double fs = 0.0;
  const auto rate = frf::meta_number(log.metadata, "sample_rate_hz");
  if (log.has("t")) {
    const std::span<const double> t = log.column("t");
    fs = static_cast<double>(t.size() - 1) / (t.back() - t.front());
    if (rate && std::abs(*rate - fs) <= 1e-6 * *rate) fs = *rate;
  } else if (rate) {
    fs = *rate;
  }
  if (f.sample_rate_hz) {
    if ((log.has("t") || rate) && std::abs(*f.sample_rate_hz - fs) > 1e-6 * fs) {
      throw frf::InputError("", 0, "--fs",
                            frf::format_double(*f.sample_rate_hz) + " Hz disagrees with the " +
                                (log.has("t") ? "time column" : "sample_rate_hz") + " of " + path +
                                " (" + frf::format_double(fs) + " Hz)");
    }
    fs = *f.sample_rate_hz;
  }
  return fs;
}

/// The record of `log` (named `path` in messages): views of its columns, rescaled copies where
/// a scale is not 1.
Record record_of(const LogView& log, const std::string& path, const Flags& f, LoadNotes& notes) {
  std::string& output_name = notes.output_name;
  Record rec;
  rec.fs = sample_rate(log, path, f);
  auto column = [&](const std::string& name, const char* flag) {
    if (!log.has(name)) {
      std::string names;
      for (const auto& c : log.columns) names += (names.empty() ? "" : ", ") + c.first;
      throw frf::InputError(path, 0, flag,
                            "column '" + name + "' is not in the log (it has " + names + ")");
    }
    return log.column(name);
  };
  auto scaled = [&rec](std::span<const double> values, double scale) {
    if (scale == 1.0) return values;
    std::vector<double> copy(values.size());
    std::transform(values.begin(), values.end(), copy.begin(),
                   [scale](double v) { return v * scale; });
    return rec.own(std::move(copy));
  };
  if (output_name.empty()) output_name = f.output.empty() ? default_output(log) : f.output;
  const std::string& ref = f.reference.empty() ? std::string("ref") : f.reference;
  if (!f.reference.empty()) column(ref, "--reference");
  rec.u = scaled(column(f.input, "--input"), f.input_scale);
  rec.y = scaled(column(output_name, "--output"), f.output_scale);
  if (log.has(ref)) rec.r = log.column(ref);
  if (const auto hold = frf::find_meta(log.metadata, "hold")) rec.hold = *hold;
  set_excited_band(log.metadata, rec);
  set_period(log.metadata, f, rec);
  return rec;
}

/// The record of a log read from `path` (or made in memory), which it owns: resampled when
/// --resample asks, and holding only the columns it views.
Record owning_record(frf::TimeLog log, const std::string& path, const Flags& f, LoadNotes& notes) {
  if (f.resample && log.has("t")) {
    frf::ResampleReport rep;
    log = frf::resample_to_mean_step(log, &rep);
    std::ostringstream s;
    s << "  " << path << ": resampled onto the mean step " << frf::format_double(rep.step_s)
      << " s (worst jitter " << frf::format_double(rep.worst_jitter) << " of a step at row "
      << rep.worst_row << ")\n";
    notes.summary += s.str();
  }
  auto owned = std::make_shared<frf::TimeLog>(std::move(log));
  Record rec = record_of(view_of(*owned), path, f, notes);
  for (std::vector<double>& c : owned->columns) {
    if (c.data() != rec.u.data() && c.data() != rec.y.data() && c.data() != rec.r.data()) {
      std::vector<double>().swap(c);  // 80 MB a column at 1e7 samples
    }
  }
  rec.log = std::move(owned);
  return rec;
}

// How often the output must be differentiated to be the acceleration (docs/FORMATS.md §5,
// --output-quantity): 0, 1 or 2. acc_m, vel_m, pos_m and their link-side acc_l, vel_l, pos_l
// say their quantity; any other column needs --output-quantity, which must not contradict them.
int derivatives_to_acceleration(const std::string& column, const std::string& quantity) {
  static const std::vector<std::pair<std::string, std::string>> named = {
      {"acc_m", "acceleration"}, {"vel_m", "velocity"}, {"pos_m", "position"},
      {"acc_l", "acceleration"}, {"vel_l", "velocity"}, {"pos_l", "position"}};
  const auto it = std::find_if(named.begin(), named.end(),
                               [&column](const auto& entry) { return entry.first == column; });
  if (it == named.end() && quantity.empty()) {
    throw frf::InputError("", 0, "--output-quantity",
                          "needed for column '" + column +
                              "' (not acc_m, vel_m, pos_m or their _l): acceleration, velocity "
                              "or position");
  }
  if (it != named.end() && !quantity.empty() && quantity != it->second) {
    throw frf::InputError("", 0, "--output-quantity",
                          quantity + " contradicts column '" + column + "', a " + it->second);
  }
  const std::string& q = quantity.empty() ? it->second : quantity;
  return q == "position" ? 2 : q == "velocity" ? 1 : 0;
}

// The side the output is measured on: --output-side, else link for acc_l, vel_l and pos_l and
// motor for any other column.
std::string output_side(const std::string& column, const Flags& f) {
  if (!f.output_side.empty()) return f.output_side;
  return column == "acc_l" || column == "vel_l" || column == "pos_l" ? "link" : "motor";
}

// The FRF's units (docs/FORMATS.md §2): (rad/s²)/(N·m) when the input is torque (tau_m, or a
// torque constant given), else per the logged input unit, which note_units then says.
bool torque_input(const EstimateFlags& f) { return f.input == "tau_m" || f.input_scale != 1.0; }

std::string logged_unit(const EstimateFlags& f) {
  return f.input_unit.empty() ? (torque_input(f) ? "N·m" : "input unit") : f.input_unit;
}

std::string frf_unit(const EstimateFlags& f) {
  return torque_input(f) ? "(rad/s²)/(N·m)" : "(rad/s²)/" + logged_unit(f);
}

void set_units(const EstimateFlags& f, frf::Frf& result) {
  result.set_meta("input_unit", logged_unit(f));
  if (f.input_scale != 1.0) result.set_meta("torque_constant", frf::format_double(f.input_scale));
  result.set_meta("frf_unit", frf_unit(f));
}

void note_units(const EstimateFlags& f, LoadNotes& notes) {
  if (torque_input(f)) return;
  notes.summary += "  units " + frf_unit(f) + ": no torque constant given (--torque-constant K, " +
                   "N·m per " + logged_unit(f) + ", makes them SI)\n";
}

// The LPM estimate refined by the poles of its own lumped fit (docs/MATH.md §6.6), with what was
// done in the FRF's lpm_poles_from and the summary.
frf::Frf refine(const match::PoleEstimator& estimate, frf::Frf first, LoadNotes& notes) {
  match::RefinedEstimate r = match::refine_by_poles(std::move(first), estimate);
  if (r.passes == 0) {
    r.frf.set_meta("lpm_poles_from", "none: " + r.note);
    return std::move(r.frf);
  }
  const std::string passes = std::to_string(r.passes) + (r.passes == 1 ? " pass" : " passes");
  r.frf.set_meta("lpm_poles_from", r.model + " fit, " + passes + ", " + r.note);
  std::string poles;
  for (const frf::Mode& p : r.poles) {
    poles += (poles.empty() ? "" : ", ") + frf::num(p.omega_rad_s / (2.0 * std::numbers::pi)) +
             " Hz ζ " + frf::num(p.zeta);
  }
  notes.summary +=
      "  LPM with the poles of its own " + r.model + " fit (" + poles + "; " + passes + ")\n";
  return std::move(r.frf);
}

// The estimator `--estimator auto` stands for (docs/FORMATS.md §5, docs/MATH.md §6.2): per
// period when every record's excitation repeats, else LPM of the closed loop when every record
// has a reference, else the averaged Welch H1 for several records or a --segment-samples given,
// else LPM.
std::string choose_estimator(const Flags& f, const std::vector<Record>& records) {
  if (f.estimator != "auto") return f.estimator;
  const auto all = [&records](auto&& pred) {
    return std::all_of(records.begin(), records.end(), pred);
  };
  if (all([](const Record& r) { return r.period.has_value(); })) return "periodic";
  if (all([](const Record& r) { return !r.r.empty(); })) return "lpm_closed_loop";
  return records.size() > 1 || f.segment_samples != 0 ? "h1" : "lpm";
}

// Runs `estimate` on the data of `path`; a data error that names no file gets that one.
template <typename F>
auto naming_the_log(const std::string& path, F&& estimate) {
  try {
    return estimate();
  } catch (const frf::InputError& e) {
    if (!e.file().empty() || e.field().rfind("--", 0) == 0) throw;
    throw frf::InputError(path, 0, e.field(), e.reason());
  }
}

// The per-period estimate of `rec` (docs/MATH.md §6.3) on its excited band.
frf::Frf periodic_record(const Record& rec, const Flags& f, double fs) {
  if (!rec.period) {
    throw frf::InputError("", 0, "u",
                          "--estimator periodic: the excitation repeats no period (give "
                          "--period-samples)");
  }
  frf::PeriodicOptions o;
  o.period_samples = *rec.period;
  o.skip_periods = f.skip_periods;
  if (rec.band_hz) {
    o.f0_hz = rec.band_hz->first;
    o.f1_hz = rec.band_hz->second;
  }
  return frf::periodic_frf(rec.u, rec.y, fs, o);
}

// dft, periodic, lpm or lpm_closed_loop: one FRF per record, averaged (frf::average_records).
// lpm uses `poles` (frf::LpmOptions::poles), the others none.
frf::Frf per_record_frf(const std::vector<Record>& records, const std::vector<std::string>& logs,
                        const Flags& f, double fs, const std::vector<frf::Mode>& poles) {
  std::vector<frf::Frf> parts;
  for (std::size_t i = 0; i < records.size(); ++i) {
    const Record& rec = records[i];
    if (f.estimator == "dft") {
      if (!rec.band_hz) {
        throw frf::InputError(logs[i], 0, "u",
                              "--estimator dft needs an excited band: the log states none and "
                              "its input excites no line");
      }
      parts.push_back(naming_the_log(logs[i], [&] {
        return frf::dft_frf(rec.u, rec.y, fs, rec.band_hz->first, rec.band_hz->second);
      }));
    } else if (f.estimator == "periodic") {
      parts.push_back(naming_the_log(logs[i], [&] { return periodic_record(rec, f, fs); }));
    } else {
      // The excited band, else every line below fs/2 (frf::LpmOptions).
      frf::LpmOptions o;
      if (rec.band_hz) {
        o.f0_hz = rec.band_hz->first;
        o.f1_hz = rec.band_hz->second;
      }
      parts.push_back(naming_the_log(logs[i], [&] {
        if (f.estimator == "lpm") {
          o.poles = poles;
          return frf::lpm(rec.u, rec.y, fs, o);
        }
        if (rec.r.empty()) {
          throw frf::InputError("", 0, "ref",
                                "lpm_closed_loop needs a reference column (ref, or --reference)");
        }
        return frf::lpm_closed_loop(rec.r, rec.u, rec.y, fs, o);
      }));
    }
  }
  return frf::average_records(parts);
}

// Welch (h1, h2, hv, closed_loop): the spectra of every record summed, then one estimate.
frf::Frf welch_frf(const std::vector<Record>& records, const std::vector<std::string>& logs,
                   const Flags& f, double fs) {
  frf::WelchOptions o;
  o.segment_samples = f.segment_samples;
  o.overlap = f.overlap;
  o.window = *frf::window_from_string(f.window);
  o.detrend = *frf::detrend_from_string(f.detrend);
  std::size_t shortest = records.front().u.size();
  for (const Record& rec : records) shortest = std::min(shortest, rec.u.size());
  o.validate(shortest);
  frf::WelchSpectra spectra(fs, o, shortest);
  const auto estimator = *frf::estimator_from_string(f.estimator);
  for (std::size_t i = 0; i < records.size(); ++i) {
    const Record& rec = records[i];
    if (estimator == frf::Estimator::closed_loop && rec.r.empty()) {
      throw frf::InputError(
          logs[i], 0, "ref",
          "--estimator closed_loop needs a reference column (ref, or --reference)");
    }
    naming_the_log(logs[i], [&] {
      spectra.add_record(rec.u, rec.y,
                         estimator == frf::Estimator::closed_loop ? std::span<const double>(rec.r)
                                                                  : std::span<const double>());
    });
  }
  frf::Frf result = frf::estimate_frf(spectra, estimator);
  if (records.size() > 1) result.set_meta("records", std::to_string(records.size()));
  if (const auto& band = records.front().band_hz) frf::keep_band(result, band->first, band->second);
  return result;
}

// The flags' own rules (docs/FORMATS.md §5); throws InputError naming the flag.
void check_flags(const EstimateFlags& f) {
  if (!(f.input_scale != 0.0 && std::isfinite(f.input_scale))) {
    throw frf::InputError("", 0, "--input-scale", "must be a non-zero number");
  }
  if (f.input_unit.find_first_of("\n#,") != std::string::npos) {
    throw frf::InputError("", 0, "--input-unit", "must not hold a line break, '#' or ','");
  }
  if (!(f.output_scale != 0.0 && std::isfinite(f.output_scale))) {
    throw frf::InputError("", 0, "--output-scale", "must be a non-zero number");
  }
  if (f.sample_rate_hz && !(*f.sample_rate_hz > 0.0 && std::isfinite(*f.sample_rate_hz))) {
    throw frf::InputError(
        "", 0, "--fs", "must be positive and finite, got " + frf::format_double(*f.sample_rate_hz));
  }
  const bool may_be_periodic = f.estimator == "auto" || f.estimator == "periodic";
  if (!may_be_periodic && (f.period_samples != 0 || f.skip_periods)) {
    throw frf::InputError("", 0, f.period_samples != 0 ? "--period-samples" : "--skip-periods",
                          "needs --estimator periodic or auto, got " + f.estimator);
  }
}

// The FRF of a speed (order 1) or of a position's second difference (order 2) as the
// acceleration FRF, exactly (docs/MATH.md §6), with a sensor's half-sample delay under a zoh
// torque removed (§6.5).
void to_acceleration(frf::Frf& result, int order, const std::string& hold, double fs) {
  if (order == 2) {
    frf::undo_second_difference(result, fs);
  } else {
    frf::differentiate(result, order);
  }
  if (order > 0) result.set_meta("measured_quantity", order == 1 ? "velocity" : "position");
  if (order > 0 && hold == "zoh") {
    const double half = 0.5 / fs;
    frf::advance(result, half);
    result.set_meta("half_sample_removed_s", frf::format_double(half));
  }
}

// The summary line of to_acceleration's half-sample advance.
void note_half_sample(int order, const std::string& hold, double fs, LoadNotes& notes) {
  if (order == 0 || hold != "zoh") return;
  notes.summary += "  " + notes.output_name +
                   " is sampled after the zoh torque step: its half-sample delay (" +
                   frf::num(0.5 / fs * 1e3) + " ms) is removed and the FRF fitted with the " +
                   "sampled-data model of that sensor\n";
}

// The excited band and the period used, in the FRF's metadata and the summary.
void note_excitation(const Record& rec, const std::string& estimator, frf::Frf& result,
                     LoadNotes& notes) {
  if (const auto& band = rec.band_hz) {
    result.set_meta("excited_band_hz",
                    frf::format_double(band->first) + ":" + frf::format_double(band->second));
    result.set_meta("excited_band_from", rec.band_source);
    if (rec.band_source == "input spectrum") {
      notes.summary += "  excited band " + frf::num(band->first) + "-" + frf::num(band->second) +
                       " Hz, read from the input's spectrum (the log states none)\n";
    }
  }
  if (estimator == "periodic") {
    result.set_meta("period_from", rec.period_source);
    notes.summary +=
        "  periodic excitation: " + frf::find_meta(result.metadata, "periods").value_or("") +
        " periods of " + std::to_string(*rec.period) + " samples used (period from the " +
        rec.period_source + "), " +
        frf::find_meta(result.metadata, "periods_skipped").value_or("0") +
        " skipped as transient\n";
  }
}

}  // namespace

void add_estimate_options(CLI::App& app, EstimateFlags& flags) {
  app.add_option("--estimator", flags.estimator,
                 "Estimator; auto: periodic when the excitation repeats, lpm_closed_loop when the "
                 "log has a reference, h1 for several logs or --segment-samples, else lpm")
      ->check(CLI::IsMember(
          {"auto", "h1", "h2", "hv", "dft", "lpm", "closed_loop", "lpm_closed_loop", "periodic"}))
      ->capture_default_str();
  app.add_option("--reference", flags.reference,
                 "Reference (excitation) column of a closed-loop log (default ref, if there)");
  app.add_option("--period-samples", flags.period_samples,
                 "Period of a periodic excitation [samples] (default: the metadata's, else read "
                 "from the input)");
  app.add_option("--skip-periods", flags.skip_periods,
                 "Leading periods left out as transient (default 1 with at least 3 periods)");
  app.add_option("--segment-samples", flags.segment_samples,
                 "Welch segment length (default: longest power of two within a quarter)");
  app.add_option("--overlap", flags.overlap, "Welch segment overlap")->capture_default_str();
  app.add_option("--window", flags.window, "Welch window")
      ->check(CLI::IsMember({"hann", "hamming", "flattop", "rectangular"}))
      ->capture_default_str();
  app.add_option("--detrend", flags.detrend, "Per-segment detrending")
      ->check(CLI::IsMember({"none", "mean", "linear"}))
      ->capture_default_str();
  app.add_option("--input", flags.input, "Input column")->capture_default_str();
  app.add_option("--output", flags.output, "Output column (default acc_m, else pos_m, else vel_m)");
  app.add_option("--output-quantity", flags.output_quantity,
                 "What the output column is (required unless it is acc_m, vel_m or pos_m); a "
                 "velocity or position is converted to the acceleration FRF by jω or (jω)²")
      ->check(CLI::IsMember({"acceleration", "velocity", "position"}));
  app.add_option("--output-side", flags.output_side,
                 "Where the output is measured: motor or link (default link for acc_l, vel_l, "
                 "pos_l, else motor); a link-side FRF is written as acc_l")
      ->check(CLI::IsMember({"motor", "link"}));
  app.add_option("--input-scale,--torque-constant", flags.input_scale,
                 "N·m per logged input unit (a drive's torque constant for a current input)")
      ->capture_default_str();
  app.add_option("--input-unit", flags.input_unit,
                 "The logged input's unit, e.g. A or V (recorded; default N·m for tau_m or with a "
                 "torque constant)");
  app.add_option("--output-scale", flags.output_scale, "Factor to SI (rad… per logged unit)")
      ->capture_default_str();
  app.add_option("--time", flags.time, "Time column [s] (default t, if there)");
  app.add_option("--fs", flags.sample_rate_hz,
                 "Sample rate [Hz] of a log without a time column or sample_rate_hz; checked "
                 "against them otherwise");
  app.add_flag("--resample", flags.resample,
               "Interpolate a jittery t onto its mean step instead of refusing the log");
  app.add_option(
         "--lpm-poles", flags.lpm_poles,
         "auto: an lpm estimate is refined by the poles of its own lumped fit (docs/MATH.md "
         "§6.6); none: the plain local polynomials")
      ->check(CLI::IsMember({"auto", "none"}))
      ->capture_default_str();
}

namespace {

/// The FRF of the records of one experiment (named `logs` in messages).
EstimatedFrf estimate_records(std::vector<Record>& records, const std::vector<std::string>& logs,
                              const EstimateFlags& f, LoadNotes& notes) {
  const std::string& output_name = notes.output_name;
  const int order = derivatives_to_acceleration(output_name, f.output_quantity);
  const double fs = records.front().fs;
  for (std::size_t i = 1; i < records.size(); ++i) {
    if (std::abs(records[i].fs - fs) > 1e-9 * fs || records[i].hold != records[0].hold) {
      throw frf::InputError(logs[i], 0, "sample_rate_hz",
                            "the records of one experiment need the same rate and hold");
    }
  }

  // A position is estimated through its second difference, which the rigid-body drift does not
  // flood with leakage, and converted back exactly (docs/MATH.md §6.5).
  if (order == 2) {
    for (Record& rec : records) rec.y = rec.own(frf::second_difference(rec.y, fs));
  }
  Flags chosen = f;
  chosen.estimator = choose_estimator(f, records);
  const bool per_record = chosen.estimator == "dft" || chosen.estimator == "periodic" ||
                          chosen.estimator.starts_with("lpm");
  const std::string side = output_side(output_name, f);
  const auto estimate = [&](const std::vector<frf::Mode>& poles) {
    frf::Frf g = per_record ? per_record_frf(records, logs, chosen, fs, poles)
                            : welch_frf(records, logs, chosen, fs);
    to_acceleration(g, order, records.front().hold, fs);
    if (output_name != "acc_m" && output_name != "acc_l") {
      g.set_meta("measured_output", output_name);
    }
    g.set_meta("input", f.input);
    set_units(f, g);
    g.set_meta("output", side == "link" ? "acc_l" : "acc_m");
    g.set_meta("output_side", side);
    g.set_meta("sample_rate_hz", frf::format_double(fs));
    g.set_meta("hold", records.front().hold);
    return g;
  };
  frf::Frf result = estimate({});
  if (chosen.estimator == "lpm" && f.lpm_poles == "auto") {
    result = refine(estimate, std::move(result), notes);
  }
  note_half_sample(order, records.front().hold, fs, notes);
  note_units(f, notes);
  note_excitation(records.front(), chosen.estimator, result, notes);
  return {std::move(result),    chosen.estimator, output_name, order > 0, fs,
          records.front().hold, notes.summary};
}

}  // namespace

EstimatedFrf estimate_frf(const std::vector<std::string>& logs, const EstimateFlags& f) {
  check_flags(f);
  frf::ReadLogOptions opts;
  opts.require_even_time = !f.resample;
  opts.time_column = f.time;
  opts.sample_rate_known = f.sample_rate_hz.has_value();
  LoadNotes notes;
  std::vector<Record> records;
  records.reserve(logs.size());
  for (const std::string& path : logs) {
    records.push_back(owning_record(frf::read_log(path, opts), path, f, notes));
  }
  return estimate_records(records, logs, f, notes);
}

EstimatedFrf estimate_frf(const std::vector<LogView>& logs, const std::vector<std::string>& names,
                          const EstimateFlags& f) {
  check_flags(f);
  if (logs.empty() || names.size() != logs.size()) {
    throw std::invalid_argument("estimate_frf: one name per log, and at least one log");
  }
  LoadNotes notes;
  std::vector<Record> records;
  records.reserve(logs.size());
  for (std::size_t i = 0; i < logs.size(); ++i) {
    const LogView& log = logs[i];
    for (const auto& [name, values] : log.columns) {
      if (values.size() != log.columns.front().second.size()) {
        throw frf::InputError(names[i], 0, name,
                              "has " + std::to_string(values.size()) + " samples, '" +
                                  log.columns.front().first + "' " +
                                  std::to_string(log.columns.front().second.size()));
      }
    }
    // Resampling makes new columns; the views are used as they are otherwise.
    records.push_back(f.resample && log.has("t")
                          ? owning_record(time_log_of(log), names[i], f, notes)
                          : record_of(log, names[i], f, notes));
  }
  return estimate_records(records, names, f, notes);
}

Command add_estimate(CLI::App& root) {
  struct Flags {
    std::vector<std::string> logs;
    EstimateFlags estimate;
    std::string out_file;
  };
  auto flags = std::make_shared<Flags>();
  CLI::App* app =
      root.add_subcommand("estimate", "Estimate the FRF from a chirp log (or several records)");
  app->add_option("LOG", flags->logs, "Time logs (docs/FORMATS.md §1) of one experiment")
      ->required();
  add_estimate_options(*app, flags->estimate);
  add_output_option(*app, flags->out_file, "Output FRF (docs/FORMATS.md §2), - for stdout");
  auto json = add_json_flag(*app);
  return {app,
          [flags, json] {
            const Flags& f = *flags;
            check_output(f.out_file, *json);
            const EstimatedFrf est = estimate_frf(f.logs, f.estimate);
            const frf::Frf& result = est.frf;
            frf::write_frf(f.out_file, result);

            Outcome out;
            out.summary = {{"command", "estimate"},
                           {"estimator", est.estimator},
                           {"records", f.logs.size()},
                           {"lines", result.freq_hz.size()},
                           {"sample_rate_hz", est.sample_rate_hz},
                           {"hold", est.hold},
                           {"output", f.out_file},
                           {"status", "ok"}};
            if (const auto avg = frf::meta_number(result.metadata, "averages")) {
              out.summary["averages"] = static_cast<std::size_t>(*avg);
            }
            std::ostringstream human;
            human << "frfkit estimate: " << est.estimator << " on " << f.logs.size() << " log"
                  << (f.logs.size() > 1 ? "s" : "") << ", " << f.estimate.input << " -> "
                  << est.output_name
                  << (est.converted
                          ? " (converted to " +
                                frf::find_meta(result.metadata, "output").value_or("") + ")"
                          : "")
                  << ", " << result.freq_hz.size() << " lines "
                  << (result.freq_hz.empty() ? 0.0 : result.freq_hz.front()) << "-"
                  << (result.freq_hz.empty() ? 0.0 : result.freq_hz.back()) << " Hz, hold "
                  << est.hold << " -> " << (f.out_file == "-" ? "stdout" : f.out_file) << "\n"
                  << est.notes;
            out.human = human.str();
            return out;
          },
          json};
}

}  // namespace frfkit::cli
