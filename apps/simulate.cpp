// SPDX-License-Identifier: GPL-3.0-or-later
#include <cmath>
#include <filesystem>
#include <limits>
#include <memory>
#include <optional>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "cli.hpp"
#include "excitation_flags.hpp"
#include "frf/chain.hpp"
#include "frf/drive.hpp"
#include "frf/error.hpp"
#include "frf/external_plant.hpp"
#include "frf/lti_plant.hpp"
#include "frf/metadata.hpp"
#include "frf/model_file.hpp"
#include "frf/pd_servo.hpp"
#include "frf/runner.hpp"
#include "frf/sensor.hpp"
#include "frf/time_log.hpp"

namespace frfkit::cli {
namespace {

/// `frfkit simulate`: a chirp runner on a model or external plant (docs/FORMATS.md §5).
struct SimulateFlags {
  std::string plant;          // --plant P.json
  std::string plant_command;  // --plant-command CMD
  double plant_timeout_s = 10.0;
  ExcitationFlags excitation;
  std::string hold = "zoh";
  double noise_snr_db = std::numeric_limits<double>::infinity();
  double input_noise_snr_db = std::numeric_limits<double>::infinity();
  std::uint64_t seed = 1;
  long encoder_counts = 0;
  long link_encoder_counts = 0;
  double velocity_filter_hz = 0.0;
  double process_noise_snr_db = std::numeric_limits<double>::infinity();
  std::vector<double> voltage_drive;  // --voltage-drive R,L,K
  bool closed_loop = false;
  std::string inject = "torque";
  double servo_bandwidth_hz = 1.0;
  double servo_kp = 0.0;  // 0: from --servo-bandwidth and the plant's total inertia
  double servo_kd = -1.0;
  // The layout of the log written (frf::WriteLogOptions, docs/FORMATS.md §1 "Logger-style files").
  bool no_metadata = false;          // --no-metadata
  std::vector<std::string> columns;  // --columns t,tau_m,pos_m
  std::vector<std::string> rename;   // --rename tau_m=iq,pos_m=enc
  std::vector<std::string> scale;    // --scale tau_m=0.5 (SI per logged unit)
  int digits = 0;                    // --digits N (0: shortest round trip)
  std::string output;                // -o
};

std::string fmt(double v) { return frf::format_double(v); }

/// `COLUMN=VALUE` items of `flag` as pairs; throws InputError naming the flag for an item that is
/// not of that form.
std::vector<std::pair<std::string, std::string>> assignments(const std::vector<std::string>& items,
                                                             const char* flag) {
  std::vector<std::pair<std::string, std::string>> out;
  for (const std::string& item : items) {
    const std::size_t eq = item.find('=');
    if (eq == 0 || eq == std::string::npos || eq + 1 == item.size()) {
      throw frf::InputError("", 0, flag, "'" + item + "' is not COLUMN=VALUE");
    }
    out.emplace_back(item.substr(0, eq), item.substr(eq + 1));
  }
  return out;
}

frf::WriteLogOptions layout(const SimulateFlags& flags) {
  frf::WriteLogOptions o;
  o.metadata = !flags.no_metadata;
  o.columns = flags.columns;
  o.rename = assignments(flags.rename, "--rename");
  for (const auto& [name, text] : assignments(flags.scale, "--scale")) {
    const std::optional<double> factor = frf::parse_number(text);
    if (!factor) {
      std::string reason = name;
      reason.append(": '").append(text).append("' is not a number");
      throw frf::InputError("", 0, "--scale", reason);
    }
    o.scale.emplace_back(name, *factor);
  }
  o.digits = flags.digits;
  return o;
}

/// `--voltage-drive R,L,K`, if given (RunOptions::voltage_drive validates the values).
std::optional<frf::VoltageDrive> voltage_drive(const SimulateFlags& flags) {
  if (flags.voltage_drive.empty()) return std::nullopt;
  if (flags.voltage_drive.size() != 3) {
    throw frf::InputError("", 0, "--voltage-drive",
                          "expected R,L,K (ohm, henry, N·m/A), got " +
                              std::to_string(flags.voltage_drive.size()) + " values");
  }
  return frf::VoltageDrive{flags.voltage_drive[0], flags.voltage_drive[1], flags.voltage_drive[2]};
}

/// The run's options from the flags, the servo's gains apart.
frf::RunOptions run_options(const SimulateFlags& flags) {
  frf::RunOptions run;
  run.output_snr_db = flags.noise_snr_db;
  run.input_snr_db = flags.input_noise_snr_db;
  run.process_snr_db = flags.process_noise_snr_db;
  run.seed = flags.seed;
  run.encoder_counts = flags.encoder_counts;
  run.link_encoder_counts = flags.link_encoder_counts;
  run.velocity_filter_hz = flags.velocity_filter_hz;
  run.voltage_drive = voltage_drive(flags);
  run.closed_loop = flags.closed_loop;
  run.inject = *frf::injection_from_string(flags.inject);
  if (run.voltage_drive) run.voltage_drive->validate();  // before an external plant starts
  return run;
}

/// The metadata of the sensor, noise and drive options that are in use.
void option_metadata(frf::TimeLog& log, const frf::RunOptions& run) {
  if (std::isfinite(run.output_snr_db)) log.set_meta("noise_snr_db", fmt(run.output_snr_db));
  if (std::isfinite(run.input_snr_db)) log.set_meta("input_noise_snr_db", fmt(run.input_snr_db));
  if (std::isfinite(run.process_snr_db)) {
    log.set_meta("process_noise_snr_db", fmt(run.process_snr_db));
  }
  if (std::isfinite(run.output_snr_db) || std::isfinite(run.input_snr_db) ||
      std::isfinite(run.process_snr_db)) {
    log.set_meta("seed", std::to_string(run.seed));
  }
  if (run.encoder_counts > 0) log.set_meta("encoder_counts", std::to_string(run.encoder_counts));
  if (run.link_encoder_counts > 0) {
    log.set_meta("link_encoder_counts", std::to_string(run.link_encoder_counts));
  }
  if (run.velocity_filter_hz > 0.0) log.set_meta("velocity_filter_hz", fmt(run.velocity_filter_hz));
}

/// The plant a simulation runs, and how the log and summary name it.
struct SimulatedPlant {
  std::unique_ptr<frf::Plant> plant;
  std::string name;            // the log's `plant` metadata
  std::string model;           // the plant file's model, or "external"
  double total_inertia = 0.0;  // J_tot [kg·m²], 0 for an external plant
};

SimulatedPlant make_plant(const SimulateFlags& flags, double fs, frf::Hold hold) {
  SimulatedPlant out;
  if (!flags.plant.empty()) {
    const frf::PlantModel pm = frf::read_plant_model(flags.plant);
    out.model = pm.model;
    out.total_inertia = pm.total_inertia;
    out.name = std::filesystem::path(flags.plant).stem().string() + " " + out.model;
    out.plant = std::make_unique<frf::LtiPlant>(pm.system, frf::kChainOutputs,
                                                frf::LtiPlant::Options{fs, hold, true});
    return out;
  }
  if (!(flags.plant_timeout_s > 0.0)) {
    throw frf::InputError("", 0, "--plant-timeout", "must be positive");
  }
  out.model = "external";
  out.name = "command " + flags.plant_command;
  out.plant = std::make_unique<frf::ExternalPlant>(
      flags.plant_command, frf::ExternalPlant::Options{fs, flags.plant_timeout_s});
  return out;
}

/// rms and peak of every column for the summary, and a human line for each but t.
nlohmann::json column_summary(const frf::TimeLog& log, std::ostream& human) {
  nlohmann::json columns = nlohmann::json::object();
  for (std::size_t c = 0; c < log.names.size(); ++c) {
    const auto& v = log.columns[c];
    double peak = 0.0;
    for (const double x : v) peak = std::max(peak, std::abs(x));
    const double r = frf::rms(v);
    columns[log.names[c]] = {{"rms", r}, {"peak", peak}};
    if (log.names[c] != "t") {
      human << "  " << log.names[c] << ": rms " << fmt(r) << ", peak " << fmt(peak) << "\n";
    }
  }
  return columns;
}

Outcome simulate(const SimulateFlags& flags) {
  using frf::InputError;
  if (flags.plant.empty() == flags.plant_command.empty()) {
    throw InputError("", 0, "--plant", "give exactly one of --plant and --plant-command");
  }
  if (flags.output.empty()) throw InputError("", 0, "-o", "an output log file is required");
  const frf::Hold hold = *frf::hold_from_string(flags.hold);
  if (hold == frf::Hold::foh && flags.closed_loop) {
    throw InputError("", 0, "--hold",
                     "foh needs the next torque sample, so it is open loop only (use zoh with "
                     "--closed-loop)");
  }
  if (hold == frf::Hold::foh && !flags.voltage_drive.empty()) {
    throw InputError("", 0, "--hold",
                     "with --voltage-drive the voltage is held (zoh) and the current, continuous, "
                     "drives the plant (hold: foh in the log); drop --hold foh");
  }
  const frf::WriteLogOptions written = layout(flags);
  const Excitation exc = make_excitation(flags.excitation);
  const double fs = exc.sample_rate_hz;
  frf::RunOptions run = run_options(flags);

  // A voltage drive's current is continuous: the plant takes it linearly between samples.
  const SimulatedPlant sim = make_plant(flags, fs, run.voltage_drive ? frf::Hold::foh : hold);
  // The log's hold is the torque's (docs/FORMATS.md §1): with a drive K i_m, linear.
  const std::string torque_hold = run.voltage_drive ? "foh" : flags.hold;
  const std::string& plant_name = sim.name;
  const std::string& model = sim.model;
  frf::Plant& plant = *sim.plant;
  if (flags.closed_loop) {
    const frf::PdGains gains = frf::pd_servo_gains({.total_inertia = sim.total_inertia,
                                                    .bandwidth_hz = flags.servo_bandwidth_hz,
                                                    .kp = flags.servo_kp,
                                                    .kd = flags.servo_kd,
                                                    .sample_rate_hz = fs});
    run.servo_kp = gains.kp;
    run.servo_kd = gains.kd;
  }

  frf::RunResult result = frf::run_experiment(plant, exc.samples, run);
  Outcome out;
  out.summary = {{"command", "simulate"},         {"plant", plant_name}, {"model", model},
                 {"excitation", exc.description}, {"hold", torque_hold}, {"sample_rate_hz", fs}};
  if (result.status != frf::RunResult::Status::ok) {
    out.summary["status"] = "unstable";
    out.summary["reason"] = result.message;
    out.human = "frfkit simulate: unstable: " + result.message + "; no log written\n";
    out.exit_code = kExitNumerical;
    return out;
  }
  frf::TimeLog& log = result.log;
  log.set_meta("plant", plant_name);
  log.set_meta("excitation", exc.description);
  log.set_meta("hold", torque_hold);
  if (flags.closed_loop) {
    log.set_meta("servo",
                 "pd k_p=" + fmt(run.servo_kp) + " k_d=" + fmt(run.servo_kd) + " delay_samples=1");
  }
  option_metadata(log, run);
  frf::write_log(flags.output, log, written);

  std::ostringstream human;
  const double duration = static_cast<double>(log.rows()) / fs;
  human << "frfkit simulate: " << plant_name << ", " << exc.description << ", hold " << torque_hold
        << (flags.closed_loop ? ", closed loop (" + flags.inject + ")" : "") << "\n  " << log.rows()
        << " samples, " << fmt(duration) << " s at " << fmt(fs) << " Hz -> "
        << (flags.output == "-" ? "stdout" : flags.output) << "\n";
  out.summary["columns"] = column_summary(log, human);
  out.summary["samples"] = log.rows();
  out.summary["duration_s"] = duration;
  out.summary["output"] = flags.output;
  out.summary["status"] = "ok";
  out.human = human.str();
  return out;
}

}  // namespace

Command add_simulate(CLI::App& root) {
  auto flags = std::make_shared<SimulateFlags>();
  CLI::App* app = root.add_subcommand("simulate", "Run a chirp experiment on a plant and log it");
  app->add_option("--plant", flags->plant, "Plant model file (docs/FORMATS.md §4)");
  app->add_option("--plant-command", flags->plant_command,
                  "External plant program (docs/FORMATS.md §9 line protocol)");
  app->add_option("--plant-timeout", flags->plant_timeout_s,
                  "Longest wait for one answer of an external plant [s]")
      ->capture_default_str();
  add_excitation_flags(*app, flags->excitation);
  app->add_option("--hold", flags->hold, "Torque between samples: zoh (drives) or foh (linear)")
      ->check(CLI::IsMember({"zoh", "foh"}))
      ->capture_default_str();
  app->add_option("--noise-snr-db", flags->noise_snr_db, "Output noise, SNR per channel [dB]");
  app->add_option("--input-noise-snr-db", flags->input_noise_snr_db,
                  "Noise on the logged torque, SNR [dB]");
  app->add_option("--seed", flags->seed, "Noise seed")->capture_default_str();
  app->add_option("--encoder-counts", flags->encoder_counts,
                  "Motor encoder counts per revolution (quantises pos_m; vel_m, acc_m from it)");
  app->add_option("--link-encoder-counts", flags->link_encoder_counts,
                  "Link encoder counts per revolution (quantises pos_l)");
  app->add_option("--velocity-filter-hz", flags->velocity_filter_hz,
                  "Log vel_m through a first-order low-pass, -3 dB at this frequency [Hz]");
  app->add_option("--process-noise-snr-db", flags->process_noise_snr_db,
                  "White torque disturbance at the plant input, not logged, SNR [dB]");
  app->add_option("--voltage-drive", flags->voltage_drive,
                  "Voltage-commanded motor R,L,K [ohm, H, N·m/A]: the excitation is the voltage u; "
                  "logs u and the current i_m instead of tau_m (open loop)")
      ->delimiter(',');
  app->add_flag("--closed-loop", flags->closed_loop, "Run under a weak PD position servo");
  app->add_option("--inject", flags->inject,
                  "Closed loop: add the excitation at the torque or "
                  "use it as the position reference")
      ->check(CLI::IsMember({"torque", "reference"}))
      ->capture_default_str();
  app->add_option("--servo-bandwidth", flags->servo_bandwidth_hz,
                  "Closed loop: servo bandwidth around the plant's total inertia [Hz]")
      ->capture_default_str();
  app->add_option("--servo-kp", flags->servo_kp, "Closed loop: servo stiffness [N·m/rad]");
  app->add_option("--servo-kd", flags->servo_kd, "Closed loop: servo damping [N·m·s/rad]");
  app->add_flag("--no-metadata", flags->no_metadata,
                "Write no '# key: value' lines, as a drive's logger (docs/FORMATS.md §1)");
  app->add_option("--columns", flags->columns, "The columns to write, in this order (t,tau_m,…)")
      ->delimiter(',');
  app->add_option("--rename", flags->rename, "Header names to write: COLUMN=NAME,…")
      ->delimiter(',');
  app->add_option("--scale", flags->scale,
                  "Columns in other units: COLUMN=FACTOR,…, FACTOR in SI per logged unit "
                  "(logged = SI / FACTOR)")
      ->delimiter(',');
  app->add_option("--digits", flags->digits,
                  "Significant digits of the data, 1-17 (default: shortest round trip)");
  add_output_option(*app, flags->output, "Output log (docs/FORMATS.md §1), - for stdout", true);
  auto json = add_json_flag(*app);
  return {app,
          [flags, json] {
            if (*json && flags->output == "-") {
              throw frf::InputError("", 0, "--json", "cannot be used with -o -");
            }
            return simulate(*flags);
          },
          json};
}

}  // namespace frfkit::cli
