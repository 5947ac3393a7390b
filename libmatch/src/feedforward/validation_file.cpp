// SPDX-License-Identifier: GPL-3.0-or-later
#include "match/validation_file.hpp"

#include <algorithm>
#include <cmath>
#include <ostream>
#include <utility>

#include <nlohmann/json.hpp>

#include "common/atomic_file.hpp"
#include "common/finite_or_null.hpp"
#include "common/json_lines.hpp"
#include "frf/error.hpp"
#include "match/inverse_model.hpp"

namespace match::ffw {
namespace {

using nlohmann::json;
using nlohmann::ordered_json;

class Reader {
 public:
  explicit Reader(frf::JsonSource source) : text_(source.text), name_(std::move(source.name)) {}

  // `field` may be indexed ("limits[2]"): the line is that of its key.
  [[noreturn]] void fail(const std::string& field, const std::string& reason) const {
    throw frf::InputError(name_, frf::line_of_key(text_, field.substr(0, field.find('['))), field,
                          reason);
  }

  const json& get(const json& doc, const std::string& key) const {
    const auto it = doc.find(key);
    if (it == doc.end()) fail(key, "missing");
    return *it;
  }

  double number(const json& doc, const std::string& key) const {
    const json& v = get(doc, key);
    if (!v.is_number()) fail(key, "must be a number, got " + v.dump());
    return v.get<double>();
  }

 private:
  const std::string& text_;
  std::string name_;
};

ordered_json errors_json(const TrackingErrors& e) {
  return {{"angle_rad", e.angle_rad},
          {"speed_rad_s", e.speed_rad_s},
          {"acceleration_rad_s2", e.acceleration_rad_s2}};
}

}  // namespace

TrajectoryOptions parse_trajectory(const std::string& text, const std::string& name) {
  json doc;
  try {
    doc = json::parse(text);
  } catch (const json::parse_error& e) {
    frf::throw_json_syntax_error(name, text, e.byte, e.what());
  }
  if (!doc.is_object()) throw frf::InputError(name, 1, "json", "a trajectory is a JSON object");
  const Reader r({.text = text, .name = name});
  const json& format = r.get(doc, "format");
  if (!format.is_string() || format.get<std::string>() != "frfkit.trajectory/1") {
    r.fail("format", "expected \"frfkit.trajectory/1\", got " + format.dump());
  }
  TrajectoryOptions t;
  t.q0 = r.number(doc, "q0");
  t.q1 = r.number(doc, "q1");
  const json& limits = r.get(doc, "limits");
  if (!limits.is_array() || limits.size() != t.limits.size()) {
    r.fail("limits", "needs 4 numbers (velocity, acceleration, jerk, snap), got " +
                         (limits.is_array() ? std::to_string(limits.size()) : limits.dump()));
  }
  for (std::size_t i = 0; i < t.limits.size(); ++i) {
    if (!limits[i].is_number()) {
      r.fail("limits[" + std::to_string(i) + "]", "must be a number, got " + limits[i].dump());
    }
    t.limits[i] = limits[i].get<double>();
  }
  const double smoothing = r.number(doc, "extra_smoothing");
  if (smoothing != std::floor(smoothing) || std::abs(smoothing) > 1e6) {
    r.fail("extra_smoothing", "must be a whole number, got " + frf::format_double(smoothing));
  }
  t.extra_smoothing = static_cast<int>(smoothing);
  t.settle_s = r.number(doc, "settle_s");
  try {
    t.validate();
  } catch (const frf::InputError& e) {
    r.fail(e.field(), e.reason());
  }
  return t;
}

TrajectoryOptions read_trajectory_file(const std::string& path) {
  return parse_trajectory(frf::read_json_text(path), path);
}

std::optional<InverseModel> read_validation_inverse(const std::string& path) {
  if (path == "none") return std::nullopt;
  return read_inverse_model(path);
}

ServoGains thesis_gains(const std::string& plant_model) {
  return plant_model == "two_mass" || plant_model == "three_mass" ? ServoGains::thesis_lumped()
                                                                  : ServoGains::thesis_multi_mass();
}

std::string inverse_name(const std::optional<InverseModel>& inverse) {
  if (!inverse) return "none";
  return std::string(to_string(model_type(*inverse)));
}

namespace {

ordered_json uncertainty_json(const ValidationReport& report) {
  const TrackingSpread& s = report.spread;
  const double nominal = report.result.max_error.angle_rad;
  const bool ok = report.result.status == ValidationStatus::ok;
  return {{"draws", s.draws},
          {"seed", report.draw->seed},
          {"unstable_draws", s.unstable},
          {"max_error_angle_rad",
           {{"p5", frf::finite_or_null(s.p5)},
            {"p50", frf::finite_or_null(s.p50)},
            {"p95", frf::finite_or_null(s.p95)}}},
          {"nominal_within_p5_p95", ok && s.holds(nominal)}};
}

}  // namespace

std::string validation_result_json(const ValidationReport& report) {
  const ValidationOptions& o = report.options;
  const ValidationResult& r = report.result;
  ordered_json j;
  j["format"] = "frfkit.validation/1";
  j["plant"] = report.plant;
  j["inverse"] = report.inverse;
  j["feedforward"] = std::string(to_string(o.feedforward));
  j["compensation"] = std::string(to_string(o.compensation));
  j["gains"] = {{"k_p", o.servo.gains.k_p}, {"k_v", o.servo.gains.k_v}, {"T_i", o.servo.gains.T_i}};
  j["sample_rate_hz"] = r.sample_rate_hz;
  j["duration_s"] = r.duration_s;
  if (r.status == ValidationStatus::ok) {
    j["max_error"] = errors_json(r.max_error);
    j["rms_error"] = errors_json(r.rms_error);
  }
  j["status"] = std::string(to_string(r.status));
  if (r.status != ValidationStatus::ok) j["reason"] = r.reason;
  if (report.draw) j["uncertainty"] = uncertainty_json(report);
  return j.dump(2);
}

void write_validation_result(const std::string& path, const ValidationReport& report) {
  const std::string text = validation_result_json(report);
  frf::write_file_atomically(path, [&text](std::ostream& out) { out << text << '\n'; });
}

void write_validation_series(const std::string& path, const ValidationResult& result) {
  const ValidationSeries& s = result.series;
  frf::write_file_atomically(path, [&](std::ostream& out) {
    out << "# format: frfkit.validation-series/1\n# status: " << to_string(result.status)
        << "\nt,pos_l_ref,pos_l,vel_l_ref,vel_l,acc_l_ref,acc_l,pos_m_ref,pos_m,tau_ff,tau_m\n";
    for (std::size_t k = 0; k < s.t.size(); ++k) {
      for (const std::vector<double>* c :
           {&s.t, &s.pos_l_ref, &s.pos_l, &s.vel_l_ref, &s.vel_l, &s.acc_l_ref, &s.acc_l,
            &s.pos_m_ref, &s.pos_m, &s.tau_ff, &s.tau_m}) {
        if (c != &s.t) out << ',';
        out << frf::format_double((*c)[k]);
      }
      out << '\n';
    }
  });
}

}  // namespace match::ffw
