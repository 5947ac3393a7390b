// SPDX-License-Identifier: GPL-3.0-or-later
// frfkit._frfkit: the Python module's native part (pybind11) over the library and the command
// line's pipeline (apps/): what `frfkit estimate`, `features`, `match`, `identify` and `batch`
// compute, with the same flags and defaults, on files or numpy arrays. python/frfkit/__init__.py
// wraps it with keyword arguments and docstrings. Every long computation runs without the GIL.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <complex>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <span>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "batch_item.hpp"
#include "batch_manifest.hpp"
#include "batch_results.hpp"
#include "cli.hpp"
#include "common/atomic_file.hpp"
#include "estimate.hpp"
#include "frf/error.hpp"
#include "frf/features.hpp"
#include "frf/frf.hpp"
#include "frf/model_file.hpp"
#include "frf/time_log.hpp"
#include "identify_flags.hpp"
#include "match_pipeline.hpp"

namespace py = pybind11;

namespace {

using frfkit::cli::IdentifyFlags;

/// A read-only numpy view of `values`, kept alive by `owner`.
template <class T>
py::array view(const std::vector<T>& values, const py::object& owner) {
  py::array a(py::dtype::of<T>(), {values.size()}, {sizeof(T)}, values.data(), owner);
  a.attr("setflags")(py::arg("write") = false);
  return a;
}

/// The columns of a numpy array, copied (the library's records own their samples).
std::vector<double> to_vector(const py::array_t<double, py::array::forcecast>& a) {
  if (a.ndim() != 1) throw frf::InputError("", 0, "array", "must be one-dimensional");
  return {a.data(), a.data() + a.size()};
}

py::list metadata_list(const frf::Metadata& m) {
  py::list out;
  for (const auto& [k, v] : m) out.append(py::make_tuple(k, v));
  return out;
}

/// An FRF as a dict of numpy views into the FRF, which the views keep alive: freq_hz, G,
/// coherence, std_re, std_im, metadata; plus what estimate_frf reports.
py::dict frf_dict(frf::Frf frf) {
  auto* held = new frf::Frf(std::move(frf));
  const py::capsule owner(held, [](void* p) { delete static_cast<frf::Frf*>(p); });
  py::dict d;
  d["freq_hz"] = view(held->freq_hz, owner);
  d["G"] = view(held->G, owner);
  d["coherence"] = view(held->coherence, owner);
  d["std_re"] = view(held->std_re, owner);
  d["std_im"] = view(held->std_im, owner);
  d["metadata"] = metadata_list(held->metadata);
  return d;
}

/// The FRF of a dict made by frf_dict (or by hand: freq_hz, G, optional coherence, std_re,
/// std_im, metadata).
frf::Frf frf_of(const py::dict& d) {
  frf::Frf f;
  f.freq_hz = to_vector(d["freq_hz"].cast<py::array_t<double, py::array::forcecast>>());
  const auto g = d["G"].cast<py::array_t<std::complex<double>, py::array::forcecast>>();
  f.G.assign(g.data(), g.data() + g.size());
  for (const auto& [key, field] :
       {std::pair{"coherence", &f.coherence}, std::pair{"std_re", &f.std_re},
        std::pair{"std_im", &f.std_im}}) {
    if (d.contains(key) && !d[key].is_none()) {
      *field = to_vector(d[key].cast<py::array_t<double, py::array::forcecast>>());
    }
  }
  if (d.contains("metadata")) {
    for (const auto& kv : d["metadata"].cast<std::vector<std::pair<std::string, std::string>>>()) {
      f.set_meta(kv.first, kv.second);
    }
  }
  return f;
}

py::dict estimated_dict(frfkit::cli::EstimatedFrf est) {
  py::dict d = frf_dict(std::move(est.frf));
  d["estimator"] = est.estimator;
  d["output_name"] = est.output_name;
  d["hold"] = est.hold;
  d["sample_rate_hz"] = est.sample_rate_hz;
  return d;
}

py::dict estimate_logs(const std::vector<std::string>& logs, const std::vector<std::string>& args) {
  frfkit::cli::EstimatedFrf est;
  {
    const py::gil_scoped_release free;
    est = frfkit::cli::estimate_frf(logs, frfkit::cli::parse_identify_flags(args).estimate);
  }
  return estimated_dict(std::move(est));
}

/// One record in memory: named columns and metadata. An aligned float64 array with unit stride
/// is read where it is, without the GIL (so no other thread may write it meanwhile); any other is
/// converted once (numpy's rules), and the converted arrays are kept alive here for the call.
py::dict estimate_arrays(const py::dict& columns,
                         const std::vector<std::pair<std::string, std::string>>& metadata,
                         const std::vector<std::string>& args) {
  frfkit::cli::LogView log;
  for (const auto& [key, value] : metadata) frf::set_meta(log.metadata, key, value);
  std::vector<py::array_t<double, py::array::c_style | py::array::forcecast>> held;
  for (const auto& [name, values] : columns) {
    auto& a = held.emplace_back(
        values.cast<py::array_t<double, py::array::c_style | py::array::forcecast>>());
    if (a.ndim() != 1) throw frf::InputError("", 0, "array", "must be one-dimensional");
    if (reinterpret_cast<std::uintptr_t>(a.data()) % alignof(double) != 0) {
      a = py::array_t<double>(a.size(), a.data());  // a misaligned buffer (np.frombuffer), copied
    }
    log.columns.emplace_back(name.cast<std::string>(),
                             std::span<const double>(a.data(), static_cast<std::size_t>(a.size())));
  }
  frfkit::cli::EstimatedFrf est;
  {
    const py::gil_scoped_release free;
    est = frfkit::cli::estimate_frf({log}, {"<arrays>"},
                                    frfkit::cli::parse_identify_flags(args).estimate);
  }
  return estimated_dict(std::move(est));
}

py::dict section_dict(const frf::Section& s) {
  py::dict d;
  d["omega_rad_s"] = s.omega_rad_s;
  d["freq_hz"] = s.freq_hz;
  d["zeta"] = s.zeta;
  d["evidence"] = s.evidence;
  return d;
}

py::dict features_of(const py::dict& frf_in, double band_lo_hz, double band_hi_hz,
                     double min_coherence) {
  const frf::Frf f = frf_of(frf_in);
  frf::Features out;
  {
    const py::gil_scoped_release free;
    out = frf::extract_features(f, {.band_lo_hz = band_lo_hz,
                                    .band_hi_hz = band_hi_hz,
                                    .min_coherence = min_coherence,
                                    .max_pairs = 6});
  }
  py::dict d;
  d["status"] = std::string(frf::to_string(out.status));
  d["message"] = out.message;
  d["band_hz"] = py::make_tuple(out.band_lo_hz, out.band_hi_hz);
  d["dc_gain"] = out.dc_gain;
  d["hf_gain"] = out.hf_gain;
  d["collocated"] = out.collocated;
  py::list zeros, poles;
  for (const auto& s : out.anti_resonances) zeros.append(section_dict(s));
  for (const auto& s : out.resonances) poles.append(section_dict(s));
  d["anti_resonances"] = zeros;
  d["resonances"] = poles;
  d["warnings"] = out.warnings;
  d["rms_log_error"] = out.rms_log_error;
  return d;
}

/// A match's outcome: the status, the summary's reason, and the model file's JSON text (empty
/// when nothing would be written).
/// What the Python side makes a Model of: the chosen candidate's status and message, and the
/// model file's text (empty when none would be written). Needs no GIL.
struct Matched {
  std::string status, message, model_json;
};

Matched matched(const frfkit::cli::MatchedModel& m) {
  const match::Candidate& chosen = m.choice.candidates[m.choice.chosen];
  return {.status = std::string(match::to_string(chosen.outcome.status)),
          .message = chosen.outcome.message,
          .model_json = m.file ? frf::model_file_text("<model>", *m.file) : std::string()};
}

py::dict matched_dict(const Matched& m) {
  py::dict d;
  d["status"] = m.status;
  d["message"] = m.message;
  d["model_json"] = m.model_json;
  return d;
}

py::dict match_frf(const py::dict& frf_in, const std::vector<std::string>& args) {
  const frf::Frf frf = frf_of(frf_in);
  Matched m;
  {
    const py::gil_scoped_release free;
    const IdentifyFlags f = frfkit::cli::parse_identify_flags(args);
    m = matched(frfkit::cli::match_model(frf, f.match, {"match", ""}));
  }
  return matched_dict(m);
}

py::dict identify(const std::string& log, const std::vector<std::string>& args) {
  Matched m;
  {
    const py::gil_scoped_release free;
    const IdentifyFlags f = frfkit::cli::parse_identify_flags(args);
    const frfkit::cli::EstimatedFrf est = frfkit::cli::estimate_frf({log}, f.estimate);
    m = matched(frfkit::cli::match_model(est.frf, f.match, {"identify", log}));
  }
  return matched_dict(m);
}

/// read_log's columns as numpy views into the log, which they keep alive.
py::dict read_log(const std::string& path) {
  auto* held = new frf::TimeLog(frf::read_log(path, {}));
  const py::capsule owner(held, [](void* p) { delete static_cast<frf::TimeLog*>(p); });
  py::dict columns;
  for (std::size_t i = 0; i < held->names.size(); ++i) {
    columns[py::str(held->names[i])] = view(held->columns[i], owner);
  }
  py::dict d;
  d["columns"] = columns;
  d["metadata"] = metadata_list(held->metadata);
  return d;
}

/// The model file's text checked by the reader's own rules (frf::parse_plant_model).
void check_model(const std::string& text, const std::string& name) {
  frf::parse_plant_model(text, name);
}

void write_model(const std::string& text, const std::string& path) {
  check_model(text, path);
  frf::write_file_atomically(path, [&](std::ostream& os) { os << text << '\n'; });
}

/// The results file's header lines and column line for `manifest` (docs/FORMATS.md §8).
std::string batch_header(const std::string& manifest_path) {
  const frfkit::cli::Manifest m = frfkit::cli::read_manifest(manifest_path);
  std::ostringstream out;
  frfkit::cli::write_results_header(
      out, {.manifest_sha256 = m.sha256, .manifest_rows = m.items.size(), .shard = 1, .shards = 1});
  return out.str();
}

/// The results lines of manifest row `row` (one per method), as `frfkit batch` writes them.
std::string batch_item(const std::string& manifest_path, std::size_t row) {
  const py::gil_scoped_release free;
  const frfkit::cli::Manifest m = frfkit::cli::read_manifest(manifest_path);
  if (row >= m.items.size()) {
    throw frf::InputError(manifest_path, 0, "row",
                          std::to_string(row) + " is beyond the manifest's " +
                              std::to_string(m.items.size()) + " rows");
  }
  std::ostringstream out;
  frfkit::cli::write_result_rows(out, frfkit::cli::run_batch_item(m, m.items[row]));
  return out.str();
}

std::size_t manifest_rows(const std::string& manifest_path) {
  return frfkit::cli::read_manifest(manifest_path).items.size();
}

/// The command line's `simulate` or `validate` run in-process on `args` (its flags, as typed):
/// its exit code, its summary (the --json object) as text, and its human lines. Bad input throws
/// frf::InputError as the command would report it.
py::tuple run_command(const std::string& name, const std::vector<std::string>& args) {
  CLI::App root("frfkit");
  frfkit::cli::Command command;
  if (name == "simulate") {
    command = frfkit::cli::add_simulate(root);
  } else if (name == "validate") {
    command = frfkit::cli::add_validate(root);
  } else {
    throw frf::InputError("", 0, "command", "'" + name + "': expected simulate or validate");
  }
  std::vector<std::string> reversed(args.rbegin(), args.rend());  // CLI11 takes them from the back
  reversed.push_back(name);
  try {
    root.parse(reversed);
  } catch (const CLI::ParseError& e) {
    throw frf::InputError("", 0, "options", e.what());
  }
  frfkit::cli::Outcome out;
  {
    const py::gil_scoped_release free;
    out = command.run();
  }
  return py::make_tuple(out.exit_code, out.summary.dump(), out.human);
}

}  // namespace

PYBIND11_MODULE(_frfkit, m) {
  m.doc() = "frfkit's native part; use the frfkit package.";
  m.attr("__version__") = FRFKIT_VERSION;
  // Bad input (a malformed log, an unknown flag, a bad model) as frfkit.InputError, with the
  // library's one-line message; numerical failures stay statuses in the results.
  py::register_exception<frf::InputError>(m, "InputError", PyExc_ValueError);
  m.def("estimate_logs", &estimate_logs, py::arg("logs"), py::arg("args"));
  m.def("estimate_arrays", &estimate_arrays, py::arg("columns"), py::arg("metadata"),
        py::arg("args"));
  m.def("features", &features_of, py::arg("frf"), py::arg("band_lo_hz"), py::arg("band_hi_hz"),
        py::arg("min_coherence"));
  m.def("match", &match_frf, py::arg("frf"), py::arg("args"));
  m.def("identify", &identify, py::arg("log"), py::arg("args"));
  m.def("read_log", &read_log, py::arg("path"));
  m.def("check_model", &check_model, py::arg("text"), py::arg("name"));
  m.def("write_model", &write_model, py::arg("text"), py::arg("path"));
  m.def("batch_header", &batch_header, py::arg("manifest"));
  m.def("batch_item", &batch_item, py::arg("manifest"), py::arg("row"));
  m.def("manifest_rows", &manifest_rows, py::arg("manifest"));
  m.def("run_command", &run_command, py::arg("name"), py::arg("args"));
}
