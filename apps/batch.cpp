// SPDX-License-Identifier: GPL-3.0-or-later
// `frfkit batch` and `frfkit batch-merge` (docs/FORMATS.md §8): many logs identified in one
// process, in parallel, with a results table, its summary, resume and shards.
#include <unistd.h>  // isatty

#include <algorithm>
#include <atomic>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <memory>
#include <set>
#include <thread>

#include "batch_item.hpp"
#include "batch_summary.hpp"
#include "cli.hpp"
#include "common/atomic_file.hpp"
#include "frf/error.hpp"

namespace frfkit::cli {
namespace {

// The signal that stops a batch (0: none); a lock-free atomic is safe in a handler and between
// the workers.
std::atomic<int> g_batch_signal{0};
static_assert(std::atomic<int>::is_always_lock_free);

// The first SIGINT or SIGTERM stops the batch taking items; a second one ends it at once, as the
// default action does (signal() is async-signal-safe).
extern "C" void on_batch_signal(int sig) {
  g_batch_signal = sig;
  std::signal(sig, SIG_DFL);
}

struct BatchFlags {
  std::string manifest;
  std::string out_file;
  unsigned jobs = 0;
  std::string shard = "1/1";
  bool resume = false;
  std::string compare = "method";
};

/// The results file's header for manifest `m` and the shard `text` ("K/N") of it.
ResultsHeader results_header(const Manifest& m, const std::string& text) {
  ResultsHeader h;
  h.manifest_sha256 = m.sha256;
  h.manifest_rows = m.items.size();
  unsigned k = 0, n = 0;
  char end = 0;
  if (std::sscanf(text.c_str(), "%u/%u%c", &k, &n, &end) != 2 || k < 1 || k > n) {
    throw frf::InputError("", 0, "--shard", "expected K/N with 1 <= K <= N, got '" + text + "'");
  }
  h.shard = k;
  h.shards = n;
  return h;
}

/// RESULTS.csv → RESULTS.summary.json.
std::string summary_path(const std::string& results) {
  std::filesystem::path p(results);
  return (p.parent_path() / (p.stem().string() + ".summary.json")).string();
}

/// This run's items in manifest order (`order`), those without rows yet (`todo`).
struct BatchPlan {
  std::vector<std::size_t> order, todo;
};

/// Progress on stderr: one rewritten line on a terminal, else a plain line every 1 %. The rate
/// and the ETA are of this run's items (not those a --resume kept).
class Progress {
 public:
  explicit Progress(const BatchPlan& plan)
      : total_(plan.order.size()),
        already_(plan.order.size() - plan.todo.size()),
        tty_(isatty(STDERR_FILENO) == 1),
        start_(std::chrono::steady_clock::now()) {}

  void show(std::size_t done, std::size_t failed, bool last) {
    const std::size_t step = std::max<std::size_t>(1, total_ / 100);
    if (!tty_ && !last && done < shown_ + step) return;
    shown_ = done;
    const double s =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
    const double rate = s > 0.0 ? static_cast<double>(done - already_) / s : 0.0;
    const double eta = rate > 0.0 ? static_cast<double>(total_ - done) / rate : 0.0;
    std::fprintf(stderr, "%sbatch: %zu/%zu items, %zu failed, %.2f items/s, ETA %.0f s%s",
                 tty_ ? "\r\033[K" : "", done, total_, failed, rate, eta,
                 tty_ && !last ? "" : "\n");
  }

 private:
  std::size_t total_, already_, shown_ = 0;
  bool tty_;
  std::chrono::steady_clock::time_point start_;
};

/// The items of one run: their result rows by manifest row, which of them are filled, and how
/// far the results file has been written. Workers fill a slot and then mark it ready; the main
/// thread streams the ready rows to the file in manifest order.
class BatchSlots {
 public:
  explicit BatchSlots(std::size_t items) : rows_(items), ready_(items) {}

  /// The rows of `item` are complete (a worker's last touch of its slot).
  void fill(std::size_t item, std::vector<ResultRow> rows) {
    rows_[item] = std::move(rows);
    ready_[item].store(true, std::memory_order_release);
  }
  bool ready(std::size_t item) const { return ready_[item].load(std::memory_order_acquire); }

  /// Writes the rows of `order` from where the file stands while they are ready; with `to_end`
  /// past the items that are not (an interrupted run leaves them out).
  void stream(const std::vector<std::size_t>& order, std::ostream& out, bool to_end) {
    for (; written_ < order.size(); ++written_) {
      const std::size_t item = order[written_];
      if (ready(item)) {
        write_result_rows(out, rows_[item]);
      } else if (!to_end) {
        break;
      }
    }
    out.flush();
  }

  /// Every row, in manifest order.
  std::vector<ResultRow> all() const {
    std::vector<ResultRow> out;
    for (const auto& r : rows_) out.insert(out.end(), r.begin(), r.end());
    return out;
  }

 private:
  std::vector<std::vector<ResultRow>> rows_;
  std::vector<std::atomic<bool>> ready_;
  std::size_t written_ = 0;
};

/// Runs `plan.todo` on `jobs` threads until done or a signal, streaming the rows to `out`.
void run_items(const Manifest& m, const BatchPlan& plan, unsigned jobs, BatchSlots& slots,
               std::ostream& out) {
  std::atomic<std::size_t> next{0}, done{0}, failed{0};
  const std::vector<std::size_t>& todo = plan.todo;
  const auto worker = [&] {
    for (std::size_t i = next++; i < todo.size() && g_batch_signal == 0; i = next++) {
      std::vector<ResultRow> rows = run_batch_item(m, m.items[todo[i]]);
      const bool bad = std::any_of(rows.begin(), rows.end(),
                                   [](const ResultRow& r) { return r.status != "ok"; });
      slots.fill(todo[i], std::move(rows));
      failed += bad ? 1 : 0;
      ++done;
    }
  };
  const std::size_t already = plan.order.size() - todo.size();
  Progress progress(plan);
  {
    std::vector<std::jthread> pool;
    for (unsigned j = 0; j < jobs; ++j) pool.emplace_back(worker);
    while (done < todo.size() && g_batch_signal == 0) {
      std::this_thread::sleep_for(std::chrono::milliseconds(100));
      slots.stream(plan.order, out, false);
      if (done < todo.size()) progress.show(already + done, failed, false);
    }
  }
  slots.stream(plan.order, out, true);
  progress.show(already + done, failed, true);
}

/// The rows of an earlier run of the same manifest and shard kept by --resume, by item.
void resumed_rows(const std::string& path, const ResultsHeader& h, BatchSlots& slots,
                  std::size_t items) {
  if (!std::filesystem::exists(path)) return;
  ResultsFile old = read_results(path);
  const auto shard = [](const ResultsHeader& x) {
    return std::to_string(x.shard) + "/" + std::to_string(x.shards);
  };
  if (old.header.manifest_sha256 != h.manifest_sha256 || shard(old.header) != shard(h)) {
    throw frf::InputError(path, 0, "--resume",
                          "not resumed: the results are of manifest " +
                              old.header.manifest_sha256.substr(0, 12) + "…, shard " +
                              shard(old.header) + "; this run is of " +
                              h.manifest_sha256.substr(0, 12) + "…, shard " + shard(h));
  }
  std::vector<std::vector<ResultRow>> by_item(items);
  for (ResultRow& r : old.rows) {
    const std::size_t i = r.item.row;
    if (i >= items || i % h.shards != h.shard - 1) {
      throw frf::InputError(path, 0, "row", "row " + std::to_string(i) + " is not in this shard");
    }
    for (const ResultRow& kept : by_item[i]) {
      if (kept.item.method == r.item.method) {
        throw frf::InputError(path, 0, "row", "row " + std::to_string(i) + " repeated");
      }
    }
    by_item[i].push_back(std::move(r));
  }
  for (std::size_t i = 0; i < items; ++i) {
    if (!by_item[i].empty()) slots.fill(i, std::move(by_item[i]));
  }
}

/// Where a run's results went, and how its summary is grouped and shown.
struct SummaryOut {
  std::string command;  ///< batch or batch-merge
  std::string out_file;
  std::string compare;
  bool json = false;
};

/// Writes the summary beside the results and prints its table on stdout.
Outcome finish(const std::vector<ResultRow>& rows, const SummaryOut& to) {
  const nlohmann::json summary = batch_summary(rows, to.compare);
  frf::write_file_atomically(summary_path(to.out_file),
                             [&](std::ostream& out) { out << summary.dump(2) << "\n"; });
  Outcome out;
  out.summary = summary;
  out.summary["output"] = to.out_file;
  if (!to.json) std::cout << summary_table(summary);
  if (g_batch_signal != 0) {
    out.exit_code = 128 + g_batch_signal;
    out.human = "frfkit " + to.command + ": interrupted; the finished rows are in " + to.out_file +
                " (--resume runs the rest)\n";
  } else {
    out.human = "frfkit " + to.command + ": " + std::to_string(rows.size()) + " rows -> " +
                to.out_file + "\n";
  }
  return out;
}

/// batch and batch-merge write a results file and its summary beside it, never stdout.
void check_results_file(const std::string& out_file) {
  check_output(out_file, false);
  if (out_file == "-") {
    throw frf::InputError("", 0, "-o",
                          "the results go to a file (with RESULTS.summary.json beside it), not -");
  }
}

Outcome run_batch(const BatchFlags& f, bool json) {
  check_results_file(f.out_file);
  const Manifest m = read_manifest(f.manifest);
  std::error_code ec;
  if (std::filesystem::equivalent(f.out_file, f.manifest, ec)) {
    throw frf::InputError("", 0, "-o", f.out_file + " is the manifest itself");
  }
  const ResultsHeader header = results_header(m, f.shard);
  check_compare(f.compare);
  BatchSlots slots(m.items.size());
  if (f.resume) resumed_rows(f.out_file, header, slots, m.items.size());
  BatchPlan plan;
  for (std::size_t i = header.shard - 1; i < m.items.size(); i += header.shards) {
    plan.order.push_back(i);
    if (!slots.ready(i)) plan.todo.push_back(i);
  }
  g_batch_signal = 0;
  std::signal(SIGINT, on_batch_signal);
  std::signal(SIGTERM, on_batch_signal);
  const unsigned jobs = f.jobs > 0 ? f.jobs : std::max(1U, std::thread::hardware_concurrency());
  // The rows stream to a temporary file beside the results, renamed onto them at the end.
  frf::write_file_atomically(f.out_file, [&](std::ostream& out) {
    write_results_header(out, header);
    run_items(m, plan, std::min<unsigned>(jobs, std::max<std::size_t>(1, plan.todo.size())), slots,
              out);
  });
  std::signal(SIGINT, SIG_DFL);
  std::signal(SIGTERM, SIG_DFL);
  return finish(slots.all(),
                {.command = "batch", .out_file = f.out_file, .compare = f.compare, .json = json});
}

/// batch-merge: the parts of one manifest's shards, sorted by row, every row once.
Outcome merge_parts(const std::vector<std::string>& parts, const std::string& out_file,
                    const std::string& compare, bool json) {
  check_results_file(out_file);
  check_compare(compare);
  ResultsHeader header;
  std::vector<ResultRow> rows;
  std::set<std::size_t> seen;
  for (const std::string& p : parts) {
    ResultsFile part = read_results(p);
    if (header.manifest_sha256.empty()) header = part.header;
    if (part.header.manifest_sha256 != header.manifest_sha256) {
      throw frf::InputError(p, 0, "manifest_sha256", "a part of another manifest");
    }
    std::set<std::size_t> here;
    for (ResultRow& r : part.rows) {
      if (r.item.row >= header.manifest_rows) {
        throw frf::InputError(p, 0, "row",
                              "row " + std::to_string(r.item.row) + " is beyond the manifest's " +
                                  std::to_string(header.manifest_rows) + " rows");
      }
      if (seen.count(r.item.row) > 0) {
        throw frf::InputError(p, 0, "row", "row " + std::to_string(r.item.row) + " repeated");
      }
      here.insert(r.item.row);
      rows.push_back(std::move(r));
    }
    seen.insert(here.begin(), here.end());
  }
  for (std::size_t i = 0; i < header.manifest_rows; ++i) {
    if (seen.count(i) == 0) {
      throw frf::InputError("", 0, "row",
                            "manifest row " + std::to_string(i) + " (0-based) is in no part");
    }
  }
  std::stable_sort(rows.begin(), rows.end(),
                   [](const ResultRow& a, const ResultRow& b) { return a.item.row < b.item.row; });
  header.shard = header.shards = 1;
  write_results(out_file, header, rows);
  return finish(rows,
                {.command = "batch-merge", .out_file = out_file, .compare = compare, .json = json});
}

void add_compare_option(CLI::App& app, std::string& compare) {
  app.add_option("--compare", compare, "Summary grouping: method, model or strategy")
      ->capture_default_str();
}

}  // namespace

Command add_batch(CLI::App& root) {
  auto f = std::make_shared<BatchFlags>();
  CLI::App* app = root.add_subcommand(
      "batch", "Identify many logs from a manifest, in parallel, into one results table");
  app->add_option("MANIFEST", f->manifest, "Manifest (docs/FORMATS.md §8)")->required();
  app->add_option("--jobs", f->jobs, "Items at once (default: every core)");
  app->add_option("--shard", f->shard, "Run shard K of N: the rows i with i mod N = K-1")
      ->capture_default_str();
  app->add_flag("--resume", f->resume, "Keep the finished rows of RESULTS.csv, run the rest");
  add_compare_option(*app, f->compare);
  add_output_option(*app, f->out_file, "Results (docs/FORMATS.md §8)");
  auto json = add_json_flag(*app);
  return {app, [f, json] { return run_batch(*f, *json); }, json};
}

Command add_batch_merge(CLI::App& root) {
  struct Flags {
    std::vector<std::string> parts;
    std::string out_file;
    std::string compare = "method";
  };
  auto f = std::make_shared<Flags>();
  CLI::App* app =
      root.add_subcommand("batch-merge", "Merge the results of a manifest's shards, row order");
  app->add_option("PART", f->parts, "Results of `batch --shard K/N`")->required();
  add_compare_option(*app, f->compare);
  add_output_option(*app, f->out_file, "Merged results (docs/FORMATS.md §8)");
  auto json = add_json_flag(*app);
  return {app, [f, json] { return merge_parts(f->parts, f->out_file, f->compare, *json); }, json};
}

}  // namespace frfkit::cli
