// SPDX-License-Identifier: GPL-3.0-or-later
#include "frf/model_file.hpp"

#include <cmath>

#include <nlohmann/json.hpp>

#include "common/atomic_file.hpp"
#include "common/finite_or_null.hpp"
#include "common/json_lines.hpp"
#include "frf/beam_fem.hpp"
#include "frf/error.hpp"

namespace frf {
namespace {

using nlohmann::json;

/// A plant file's JSON text and the name its errors give.
class Reader {
 public:
  explicit Reader(JsonSource source) : text_(source.text), name_(std::move(source.name)) {}

  [[noreturn]] void fail(const std::string& key, const std::string& parent,
                         const std::string& reason) const {
    std::size_t line = line_of_key(text_, key, parent);
    if (line == 0 && !parent.empty()) {
      const std::size_t dot = parent.rfind('.');
      line = dot == std::string::npos
                 ? line_of_key(text_, parent)
                 : line_of_key(text_, parent.substr(dot + 1), parent.substr(0, dot));
    }
    throw InputError(name_, line, parent.empty() ? key : parent + "." + key, reason);
  }

  enum class Rule { positive, non_negative };

  double number(const json& obj, const std::string& key, Rule rule,
                const std::string& parent = "parameters") const {
    const auto it = obj.find(key);
    if (it == obj.end()) fail(key, parent, "missing");
    if (!it->is_number()) fail(key, parent, "must be a number, got " + it->dump());
    const double v = it->get<double>();
    if (!std::isfinite(v)) fail(key, parent, "must be finite");
    if (rule == Rule::positive && !(v > 0.0)) {
      fail(key, parent, "must be positive, got " + format_double(v));
    }
    if (rule == Rule::non_negative && !(v >= 0.0)) {
      fail(key, parent, "must not be negative, got " + format_double(v));
    }
    return v;
  }

  // A whole number from 1 to `max`; `why_max` (" (reason)") says where the limit comes from.
  int count(const json& obj, const std::string& key, int max,
            const std::string& why_max = "") const {
    const double v = number(obj, key, Rule::positive);
    if (v != std::floor(v) || v > max) {
      fail(key, "parameters",
           "must be a whole number from 1 to " + std::to_string(max) + why_max + ", got " +
               format_double(v));
    }
    return static_cast<int>(v);
  }

  std::vector<double> numbers(const json& obj, const std::string& key, Rule rule) const {
    const auto it = obj.find(key);
    if (it == obj.end()) fail(key, "parameters", "missing");
    if (!it->is_array()) fail(key, "parameters", "must be an array of numbers");
    std::vector<double> out;
    for (std::size_t i = 0; i < it->size(); ++i) {
      const json& v = (*it)[i];
      const std::string field = key + "[" + std::to_string(i) + "]";
      if (!v.is_number()) fail(key, "parameters", field + " must be a number, got " + v.dump());
      const double x = v.get<double>();
      if (!std::isfinite(x) || (rule == Rule::positive && !(x > 0.0)) ||
          (rule == Rule::non_negative && !(x >= 0.0))) {
        fail(key, "parameters",
             field + (rule == Rule::positive ? " must be positive" : " must not be negative") +
                 ", got " + format_double(x));
      }
      out.push_back(x);
    }
    return out;
  }

 private:
  const std::string& text_;
  std::string name_;
};

Chain read_chain(const std::string& model, const json& p, const Reader& r) {
  using Rule = Reader::Rule;
  if (model == "two_mass") {
    return two_mass_chain({.J_m = r.number(p, "J_m", Rule::positive),
                           .J_g = r.number(p, "J_g", Rule::positive),
                           .k_g = r.number(p, "k_g", Rule::positive),
                           .d_g = r.number(p, "d_g", Rule::non_negative)});
  }
  if (model == "three_mass") {
    return three_mass_chain({.J_m = r.number(p, "J_m", Rule::positive),
                             .J_g = r.number(p, "J_g", Rule::positive),
                             .J_l = r.number(p, "J_l", Rule::positive),
                             .k_g = r.number(p, "k_g", Rule::positive),
                             .k_l = r.number(p, "k_l", Rule::positive),
                             .d_g = r.number(p, "d_g", Rule::non_negative),
                             .d_l = r.number(p, "d_l", Rule::non_negative)});
  }
  // multi_mass: explicit arrays, or the lumped link of docs/MATH.md §4.
  if (p.contains("inertias")) {
    Chain c{r.numbers(p, "inertias", Rule::positive), r.numbers(p, "stiffnesses", Rule::positive),
            r.numbers(p, "dampings", Rule::non_negative)};
    if (c.inertias.size() < 2) r.fail("inertias", "parameters", "needs at least two inertias");
    if (c.stiffnesses.size() + 1 != c.inertias.size()) {
      r.fail("stiffnesses", "parameters",
             "needs one value fewer than inertias (" + std::to_string(c.inertias.size() - 1) +
                 "), got " + std::to_string(c.stiffnesses.size()));
    }
    if (c.dampings.size() != c.stiffnesses.size()) {
      r.fail("dampings", "parameters",
             "needs as many values as stiffnesses (" + std::to_string(c.stiffnesses.size()) +
                 "), got " + std::to_string(c.dampings.size()));
    }
    return c;
  }
  LumpedLink link;
  link.J_m = r.number(p, "J_m", Rule::positive);
  link.J_g = r.number(p, "J_g", Rule::positive);
  link.k_g = r.number(p, "k_g", Rule::positive);
  link.d_g = r.number(p, "d_g", Rule::non_negative);
  link.J_l = r.number(p, "J_l", Rule::positive);
  link.k_l = r.number(p, "k_l", Rule::positive);
  link.d_l = r.number(p, "d_l", Rule::non_negative);
  link.elements = r.count(p, "elements", 10000);
  if (p.contains("J_tip")) link.J_tip = r.number(p, "J_tip", Rule::non_negative);
  return lumped_link_chain(link);
}

// The beam_fem parameters of docs/FORMATS.md §4 (docs/MATH.md §5).
BeamFem read_beam(const json& p, const Reader& r) {
  using Rule = Reader::Rule;
  // Beyond a few hundred elements the dense O(n³) eigenproblem takes seconds; the modes
  // below 15 Hz converged long before.
  constexpr int kMaxElements = 500;
  BeamFem b;
  b.J_m = r.number(p, "J_m", Rule::positive);
  b.k_g = r.number(p, "k_g", Rule::positive);
  b.d_g = r.number(p, "d_g", Rule::non_negative);
  if (p.contains("gear_ratio")) {
    b.gear_ratio = r.number(p, "gear_ratio", Rule::positive);
    if (!(b.gear_ratio >= 1.0)) {
      r.fail("gear_ratio", "parameters", "must be at least 1, got " + format_double(b.gear_ratio));
    }
  }
  b.J_hub = r.number(p, "J_hub", Rule::positive);
  b.length_m = r.number(p, "length_m", Rule::positive);
  b.EI = r.number(p, "EI", Rule::positive);
  b.mass_per_length = r.number(p, "mass_per_length", Rule::positive);
  b.elements = r.count(p, "elements", kMaxElements);
  b.tip_mass = r.number(p, "tip_mass", Rule::non_negative);
  b.tip_inertia = r.number(p, "tip_inertia", Rule::non_negative);

  const auto d = p.find("damping");
  if (d == p.end()) r.fail("damping", "parameters", "missing");
  if (!d->is_object()) r.fail("damping", "parameters", "must be an object");
  const std::string parent = "parameters.damping";
  const auto type = d->find("type");
  if (type == d->end()) r.fail("type", parent, R"(missing ("modal" or "rayleigh"))");
  if (*type == "modal") {
    b.damping.type = BeamDamping::Type::modal;
    b.damping.zeta = r.number(*d, "zeta", Rule::non_negative, parent);
  } else if (*type == "rayleigh") {
    b.damping.type = BeamDamping::Type::rayleigh;
    b.damping.alpha = r.number(*d, "alpha", Rule::non_negative, parent);
    b.damping.beta = r.number(*d, "beta", Rule::non_negative, parent);
  } else {
    r.fail("type", parent, R"(must be "modal" or "rayleigh", got )" + type->dump());
  }
  if (p.contains("modes")) {
    b.modes = r.count(p, "modes", b.flexible_modes(),
                      " (the flexible modes of " + std::to_string(b.elements) + " elements)");
  }
  return b;
}

}  // namespace

PlantModel parse_plant_model(const std::string& text, const std::string& name) {
  json doc;
  try {
    doc = json::parse(text);
  } catch (const json::parse_error& e) {
    throw_json_syntax_error(name, text, e.byte, e.what());
  }
  const Reader r({.text = text, .name = name});
  if (!doc.is_object()) throw InputError(name, 1, "json", "a model file is a JSON object");
  const auto fmt = doc.find("format");
  if (fmt == doc.end()) r.fail("format", "", "missing (expected \"frfkit.model/1\")");
  if (!fmt->is_string() || fmt->get<std::string>() != "frfkit.model/1") {
    r.fail("format", "", "expected \"frfkit.model/1\", got " + fmt->dump());
  }
  const auto model = doc.find("model");
  if (model == doc.end()) r.fail("model", "", "missing");
  const std::string m = model->is_string() ? model->get<std::string>() : model->dump();
  if (m != "two_mass" && m != "three_mass" && m != "multi_mass" && m != "beam_fem") {
    r.fail("model", "",
           "unknown model '" + m + "' (expected two_mass, three_mass, multi_mass or beam_fem)");
  }
  const auto params = doc.find("parameters");
  if (params == doc.end()) r.fail("parameters", "", "missing");
  if (!params->is_object()) r.fail("parameters", "", "must be an object");
  if (m == "beam_fem") {
    const BeamFem beam = read_beam(*params, r);
    return {m, {}, beam_fem_state_space(beam), beam.total_inertia()};
  }
  Chain chain = read_chain(m, *params, r);
  StateSpace system = decoupled_state_space(chain);
  const double total_inertia = chain.total_inertia();
  return {m, std::move(chain), std::move(system), total_inertia};
}

namespace {

using nlohmann::ordered_json;

ordered_json array_of(const std::vector<double>& values) {
  ordered_json a = ordered_json::array();
  for (const double v : values) a.push_back(v);
  return a;
}

ordered_json object_of(const std::vector<std::pair<std::string, double>>& values) {
  ordered_json o = ordered_json::object();
  for (const auto& [key, value] : values) o[key] = value;
  return o;
}

/// The `fit` object of docs/FORMATS.md §4.
ordered_json fit_of(const ModelFile& m) {
  ordered_json fit = {{"method", m.method},
                      {"start", m.start},
                      {"band_hz", {m.band_lo_hz, m.band_hi_hz}},
                      {"band_reason", m.band_reason},
                      {"rms_log_error", m.rms_log_error},
                      {"rms_db", m.rms_db},
                      {"rms_deg", m.rms_deg},
                      {"iterations", m.iterations},
                      {"status", m.status}};
  if (m.has_delay) fit["delay_s"] = m.delay_s;
  if (m.has_friction) fit["d_m"] = m.friction;
  return fit;
}

/// `covariance`: the names in std's order, and the matrix by rows.
ordered_json covariance_of(const ModelFile& m) {
  ordered_json names = ordered_json::array();
  for (const auto& [name, value] : m.std) names.push_back(name);
  ordered_json rows = ordered_json::array();
  const std::size_t p = m.std.size();
  for (std::size_t a = 0; a < p; ++a) {
    ordered_json row = ordered_json::array();
    for (std::size_t b = 0; b < p; ++b) row.push_back(m.covariance[a * p + b]);
    rows.push_back(std::move(row));
  }
  return {{"parameters", names}, {"matrix", rows}};
}

ordered_json predicted_of(const PredictedTracking& t) {
  return {{"nominal", finite_or_null(t.nominal)},
          {"p5", finite_or_null(t.p5)},
          {"p50", finite_or_null(t.p50)},
          {"p95", finite_or_null(t.p95)}};
}

/// `tracking` (docs/FORMATS.md §4).
ordered_json tracking_of(const ModelFile& m) {
  ordered_json t = {{"move", "default"},
                    {"gains", {{"k_p", m.k_p}, {"k_v", m.k_v}, {"T_i", m.T_i}}},
                    {"reference", {{"model", m.reference_model}, {"method", m.reference_method}}},
                    {"draws", m.draws},
                    {"seed", m.seed},
                    {"max_error_angle_rad", predicted_of(m.tracking)}};
  if (m.target_error_rad > 0.0) {
    t["target_error_rad"] = m.target_error_rad;
    t["record_factor"] = finite_or_null(m.record_factor);
  }
  return t;
}

/// `selection` (docs/FORMATS.md §4).
ordered_json selection_of(const ModelFile& m) {
  ordered_json candidates = ordered_json::array();
  bool predicted = false;
  for (const PredictedTracking& c : m.selection) {
    ordered_json j = {{"model", c.model}, {"method", c.method}, {"status", c.status}};
    if (c.predicted) j["max_error_angle_rad"] = predicted_of(c);
    j["chosen"] = c.chosen;
    candidates.push_back(std::move(j));
    predicted = predicted || c.predicted;
  }
  return {{"by", predicted ? "smallest predicted p95"
                           : "first ok of three_mass fit, two_mass fit, three_mass closed form, "
                             "two_mass closed form (no fit with a covariance to predict from)"},
          {"candidates", candidates}};
}

}  // namespace

std::string model_file_text(const std::string& path, const ModelFile& m) {
  ordered_json j;
  j["format"] = "frfkit.model/1";
  j["model"] = m.model;
  j["parameters"] = object_of(m.parameters);
  if (m.model != "two_mass" && m.model != "three_mass") {
    throw InputError(path, 0, "model",
                     "an inverse model is two_mass or three_mass, got '" + m.model + "'");
  }
  try {
    parse_plant_model(j.dump(), path);
  } catch (const InputError& e) {
    throw InputError(path, 0, e.field(), e.reason());  // no line: nothing is written
  }
  j["matched"] = {{"strategy", m.strategy},
                  {"anti_resonances_rad_s", array_of(m.anti_resonances_rad_s)},
                  {"resonances_rad_s", array_of(m.resonances_rad_s)},
                  {"dc_gain", m.dc_gain}};
  if (!m.std.empty()) j["std"] = object_of(m.std);
  if (!m.std.empty() && m.covariance.size() == m.std.size() * m.std.size()) {
    j["covariance"] = covariance_of(m);
  }
  j["fit"] = fit_of(m);
  j["source"] = {{"file", m.source_file}, {"sha256", m.source_sha256}};
  if (!m.frf_unit.empty()) j["source"]["frf_unit"] = m.frf_unit;
  j["generator"] = m.generator;
  if (!m.tracking.model.empty()) j["tracking"] = tracking_of(m);
  if (!m.selection.empty()) j["selection"] = selection_of(m);
  return j.dump(2);
}

void write_model_file(const std::string& path, const ModelFile& m) {
  const std::string text = model_file_text(path, m);
  write_file_atomically(path, [&](std::ostream& os) { os << text << '\n'; });
}

PlantModel read_plant_model(const std::string& path) {
  return parse_plant_model(read_json_text(path), path);
}

}  // namespace frf
