// SPDX-License-Identifier: GPL-3.0-or-later
#include "frf/external_plant.hpp"

#include <fcntl.h>
#include <poll.h>
#include <pthread.h>
#include <spawn.h>
#include <sys/types.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cerrno>
#include <charconv>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstring>
#include <optional>
#include <stdexcept>
#include <string_view>
#include <system_error>
#include <thread>
#include <utility>

#include "frf/error.hpp"

namespace frf {
namespace {

using Clock = std::chrono::steady_clock;

// How long a plant may take to exit once its pipes are closed, and again after SIGTERM.
constexpr std::chrono::milliseconds kExitGrace{1000};
constexpr std::size_t kReadBufferBytes = std::size_t{1} << 16;
constexpr std::size_t kWriteBufferBytes = std::size_t{1} << 13;
// A plant line longer than this is an error rather than an ever growing buffer.
constexpr std::size_t kMaxLineBytes = std::size_t{1} << 20;
// Room for one request: two shortest round-trip doubles (at most 24 characters each), ' ', '\n'.
constexpr std::size_t kMaxRequestBytes = 64;
// A bad line or field is quoted in the error up to this many characters.
constexpr std::size_t kMaxQuoteBytes = 80;
// Stands for the wait status of a child that was reaped elsewhere (SIGCHLD ignored).
constexpr int kUnknownStatus = -1;

[[noreturn]] void throw_errno(const char* what) {
  throw std::system_error(errno, std::generic_category(), what);
}

// An owned file descriptor.
class Fd {
 public:
  Fd() = default;
  explicit Fd(int fd) : fd_(fd) {}
  Fd(Fd&& other) noexcept : fd_(std::exchange(other.fd_, -1)) {}
  Fd& operator=(Fd&& other) noexcept {
    if (this != &other) {
      close();
      fd_ = std::exchange(other.fd_, -1);
    }
    return *this;
  }
  Fd(const Fd&) = delete;
  Fd& operator=(const Fd&) = delete;
  ~Fd() { close(); }

  int get() const { return fd_; }
  bool is_open() const { return fd_ >= 0; }
  void close() {
    if (fd_ >= 0) ::close(std::exchange(fd_, -1));
  }

 private:
  int fd_ = -1;
};

struct Pipe {
  Fd read_end, write_end;
};

Pipe make_pipe() {
  std::array<int, 2> fds{};
  if (::pipe2(fds.data(), O_CLOEXEC) != 0) throw_errno("pipe2");
  return {Fd(fds[0]), Fd(fds[1])};
}

void set_nonblocking(const Fd& fd) {
  const int flags = ::fcntl(fd.get(), F_GETFL);
  if (flags < 0 || ::fcntl(fd.get(), F_SETFL, flags | O_NONBLOCK) < 0) throw_errno("fcntl");
}

// Blocks SIGPIPE in this thread while it lives, so that a write to a plant that has gone
// away fails with EPIPE instead of killing the process, and discards the SIGPIPE such a
// write left pending. The process's signal dispositions stay as they are.
class SigpipeBlock {
 public:
  SigpipeBlock() {
    sigemptyset(&pipe_);
    sigaddset(&pipe_, SIGPIPE);
    pthread_sigmask(SIG_BLOCK, &pipe_, &old_);
    was_pending_ = pending();
  }
  ~SigpipeBlock() {
    if (!was_pending_ && pending()) {
      const timespec zero{};
      while (sigtimedwait(&pipe_, nullptr, &zero) < 0 && errno == EINTR) {
      }
    }
    pthread_sigmask(SIG_SETMASK, &old_, nullptr);
  }
  SigpipeBlock(const SigpipeBlock&) = delete;
  SigpipeBlock& operator=(const SigpipeBlock&) = delete;

 private:
  static bool pending() {
    sigset_t set;
    sigemptyset(&set);
    sigpending(&set);
    return sigismember(&set, SIGPIPE) == 1;
  }

  sigset_t pipe_{};
  sigset_t old_{};
  bool was_pending_ = false;
};

// The wait status of `pid` once it has exited, or nothing if it still runs after `limit`.
std::optional<int> wait_for(pid_t pid, std::chrono::milliseconds limit) {
  const Clock::time_point end = Clock::now() + limit;
  std::chrono::microseconds pause{100};
  for (;;) {
    int status = 0;
    const pid_t r = ::waitpid(pid, &status, WNOHANG);
    if (r == pid) return status;
    if (r < 0 && errno != EINTR) return kUnknownStatus;
    if (Clock::now() >= end) return std::nullopt;
    std::this_thread::sleep_for(pause);
    pause = std::min(pause * 2, std::chrono::microseconds{10000});
  }
}

bool is_space(char c) { return c == ' ' || c == '\t'; }

// The next space-separated field of `rest`, which is advanced past it; empty at the end.
std::string_view next_field(std::string_view& rest) {
  std::size_t begin = 0;
  while (begin < rest.size() && is_space(rest[begin])) ++begin;
  std::size_t end = begin;
  while (end < rest.size() && !is_space(rest[end])) ++end;
  const std::string_view field = rest.substr(begin, end - begin);
  rest.remove_prefix(end);
  return field;
}

std::size_t count_fields(std::string_view line) {
  std::size_t n = 0;
  while (!next_field(line).empty()) ++n;
  return n;
}

std::string quote(std::string_view text) {
  if (text.size() > kMaxQuoteBytes)
    return "'" + std::string(text.substr(0, kMaxQuoteBytes)) + "...'";
  return "'" + std::string(text) + "'";
}

std::string join(std::span<const Signal> signals, std::string_view separator) {
  std::string out;
  for (const Signal s : signals) {
    if (!out.empty()) out += separator;
    out += to_string(s);
  }
  return out;
}

// Why a plant that closed its output did not answer, from how it ended.
std::string ended_reason(int status, bool signalled_by_us) {
  if (signalled_by_us) return "the plant closed its output before answering";
  if (status != kUnknownStatus && WIFEXITED(status)) {
    return "the plant exited before answering (exit status " + std::to_string(WEXITSTATUS(status)) +
           ")";
  }
  if (status != kUnknownStatus && WIFSIGNALED(status)) {
    return "the plant was killed by signal " + std::to_string(WTERMSIG(status)) +
           " before answering";
  }
  return "the plant exited before answering";
}

void check_option(double value, const char* name) {
  if (!(std::isfinite(value) && value > 0.0)) {
    throw std::invalid_argument(std::string("ExternalPlant: Options::") + name +
                                " must be positive and finite, got " + format_double(value));
  }
}

}  // namespace

struct ExternalPlant::Impl {
  Impl(std::string cmd, const Options& opts);
  ~Impl() { stop(kExitGrace); }
  Impl(const Impl&) = delete;
  Impl& operator=(const Impl&) = delete;

  // How a stopped plant ended: its wait status, and whether it had to be sent SIGTERM.
  struct Ended {
    int status = kUnknownStatus;
    bool signalled = false;
  };

  void start(std::span<const Signal> expected);
  void spawn();
  Ended stop(std::chrono::milliseconds grace);
  [[noreturn]] void fail(std::size_t line, std::string field, std::string reason,
                         std::chrono::milliseconds grace = kExitGrace);
  template <class Refill>
  std::string_view read_line(std::size_t line, const Refill& refill);
  std::optional<std::string_view> take_line();
  void write_some();
  void read_some(std::size_t line);
  std::vector<Signal> parse_outputs(std::string_view line);
  /// One answer line of the protocol and its line number (docs/FORMATS.md §9).
  struct Answer {
    std::string_view line;
    std::size_t line_no = 0;
  };
  void parse_answer(const Answer& answer, std::size_t sample);
  void step(std::span<const double> tau, const OutputBlock& out);

  std::string command;
  std::string file;  // the InputError file: "plant command 'COMMAND'"
  Options options;
  std::vector<Signal> outputs;
  std::vector<std::span<double>> dest;  // where step() writes each named output

  pid_t pid = -1;
  Fd to_plant;    // the plant's stdin
  Fd from_plant;  // the plant's stdout
  bool eof = false;
  bool failed = true;  // no running plant that step() may talk to
  // Samples answered since the start: the next answer is line answered + 2.
  std::size_t answered = 0;

  // Bytes read from the plant, [read_begin, read_end) not yet taken as lines.
  std::vector<char> read_buf;
  std::size_t read_begin = 0, read_end = 0;
  // Bytes for the plant, [write_begin, write_end) not yet written.
  std::vector<char> write_buf;
  std::size_t write_begin = 0, write_end = 0;
};

ExternalPlant::Impl::Impl(std::string cmd, const Options& opts)
    : command(std::move(cmd)),
      file("plant command '" + command + "'"),
      options(opts),
      read_buf(kReadBufferBytes),
      write_buf(kWriteBufferBytes) {
  check_option(options.sample_rate_hz, "sample_rate_hz");
  check_option(options.timeout_s, "timeout_s");
  start({});
}

void ExternalPlant::Impl::start(std::span<const Signal> expected) {
  failed = true;
  eof = false;
  answered = 0;
  read_begin = read_end = 0;
  write_begin = write_end = 0;
  const SigpipeBlock block;
  try {
    spawn();
    const std::string header = "frfkit.plant/1 " + format_double(options.sample_rate_hz) + "\n";
    std::copy(header.begin(), header.end(), write_buf.begin());
    write_end = header.size();
    std::vector<Signal> named = parse_outputs(read_line(1, [] {}));
    if (!expected.empty() &&
        !std::equal(named.begin(), named.end(), expected.begin(), expected.end())) {
      fail(1, "outputs",
           "the plant named '" + join(named, " ") + "' after reset(), '" + join(expected, " ") +
               "' before");
    }
    outputs = std::move(named);
    dest.assign(outputs.size(), {});
  } catch (...) {
    stop(kExitGrace);
    throw;
  }
  failed = false;
}

void ExternalPlant::Impl::spawn() {
  Pipe plant_stdin = make_pipe();
  Pipe plant_stdout = make_pipe();

  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_adddup2(&actions, plant_stdin.read_end.get(), STDIN_FILENO);
  posix_spawn_file_actions_adddup2(&actions, plant_stdout.write_end.get(), STDOUT_FILENO);

  // The plant starts with SIGPIPE at its default action and unblocked, whatever this thread has,
  // in a process group of its own, so that stopping it reaches what the shell started too.
  posix_spawnattr_t attr;
  posix_spawnattr_init(&attr);
  posix_spawnattr_setpgroup(&attr, 0);
  sigset_t defaults;
  sigemptyset(&defaults);
  sigaddset(&defaults, SIGPIPE);
  posix_spawnattr_setsigdefault(&attr, &defaults);
  sigset_t mask;
  pthread_sigmask(SIG_BLOCK, nullptr, &mask);
  sigdelset(&mask, SIGPIPE);
  posix_spawnattr_setsigmask(&attr, &mask);
  posix_spawnattr_setflags(&attr,
                           POSIX_SPAWN_SETSIGDEF | POSIX_SPAWN_SETSIGMASK | POSIX_SPAWN_SETPGROUP);

  std::string sh = "sh";
  std::string dash_c = "-c";
  std::array<char*, 4> argv = {sh.data(), dash_c.data(), command.data(), nullptr};
  const int rc = posix_spawn(&pid, "/bin/sh", &actions, &attr, argv.data(), environ);
  posix_spawnattr_destroy(&attr);
  posix_spawn_file_actions_destroy(&actions);
  if (rc != 0) {
    pid = -1;
    throw std::system_error(rc, std::generic_category(), "posix_spawn /bin/sh");
  }

  to_plant = std::move(plant_stdin.write_end);
  from_plant = std::move(plant_stdout.read_end);
  set_nonblocking(to_plant);
  set_nonblocking(from_plant);
}

ExternalPlant::Impl::Ended ExternalPlant::Impl::stop(std::chrono::milliseconds grace) {
  // Closing both pipes makes a plant blocked on either see end of input or EPIPE.
  to_plant.close();
  from_plant.close();
  Ended ended;
  if (pid < 0) return ended;
  std::optional<int> status = wait_for(pid, grace);
  if (!status) {
    ::kill(-pid, SIGTERM);
    ended.signalled = true;
    status = wait_for(pid, kExitGrace);
  }
  if (!status) {
    ::kill(-pid, SIGKILL);
    int killed = 0;
    while (::waitpid(pid, &killed, 0) < 0 && errno == EINTR) {
    }
    status = killed;
  }
  pid = -1;
  ended.status = *status;
  return ended;
}

void ExternalPlant::Impl::fail(std::size_t line, std::string field, std::string reason,
                               std::chrono::milliseconds grace) {
  stop(grace);
  failed = true;
  throw InputError(file, line, std::move(field), std::move(reason));
}

// Writes what is pending (refilled by `refill` when empty) and reads until a whole line of
// the plant is buffered; the line, without its end of line, stays valid until the next read.
template <class Refill>
std::string_view ExternalPlant::Impl::read_line(std::size_t line, const Refill& refill) {
  const Clock::time_point began = Clock::now();
  for (;;) {
    if (const std::optional<std::string_view> taken = take_line()) return *taken;
    if (eof) {
      if (read_begin < read_end) {  // a last line without its end of line
        const std::string_view rest(read_buf.data() + read_begin, read_end - read_begin);
        read_begin = read_end;
        return rest;
      }
      const Ended ended = stop(kExitGrace);
      fail(line, "outputs", ended_reason(ended.status, ended.signalled));
    }
    if (to_plant.is_open() && write_begin == write_end) {
      write_begin = write_end = 0;
      refill();
    }
    if (write_begin < write_end) write_some();

    const double left =
        options.timeout_s - std::chrono::duration<double>(Clock::now() - began).count();
    if (left <= 0.0) {
      fail(line, "outputs", "no answer within " + format_double(options.timeout_s) + " s",
           std::chrono::milliseconds{0});
    }
    std::array<pollfd, 2> fds{{{from_plant.get(), POLLIN, 0}, {to_plant.get(), POLLOUT, 0}}};
    const nfds_t count = write_begin < write_end ? 2 : 1;
    const int ms = static_cast<int>(std::ceil(std::min(left, 60.0) * 1000.0));
    if (::poll(fds.data(), count, ms) < 0) {
      if (errno == EINTR) continue;
      throw_errno("poll");
    }
    if (count == 2 && fds[1].revents != 0) write_some();
    if (fds[0].revents != 0) read_some(line);
  }
}

std::optional<std::string_view> ExternalPlant::Impl::take_line() {
  const char* begin = read_buf.data() + read_begin;
  const void* newline = std::memchr(begin, '\n', read_end - read_begin);
  if (newline == nullptr) return std::nullopt;
  const char* end = static_cast<const char*>(newline);
  read_begin = static_cast<std::size_t>(end - read_buf.data()) + 1;
  std::string_view line(begin, static_cast<std::size_t>(end - begin));
  if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
  return line;
}

void ExternalPlant::Impl::write_some() {
  while (write_begin < write_end) {
    const ssize_t n =
        ::write(to_plant.get(), write_buf.data() + write_begin, write_end - write_begin);
    if (n > 0) {
      write_begin += static_cast<std::size_t>(n);
    } else if (n == 0 || errno == EAGAIN) {
      return;
    } else if (errno == EPIPE) {  // the plant closed its input: read what it still says
      to_plant.close();
      write_begin = write_end = 0;
      return;
    } else if (errno != EINTR) {
      throw_errno("write to the plant");
    }
  }
}

void ExternalPlant::Impl::read_some(std::size_t line) {
  if (read_begin == read_end) {
    read_begin = read_end = 0;
  } else if (read_end == read_buf.size() && read_begin > 0) {
    std::memmove(read_buf.data(), read_buf.data() + read_begin, read_end - read_begin);
    read_end -= read_begin;
    read_begin = 0;
  }
  if (read_end == read_buf.size()) {
    if (read_buf.size() >= kMaxLineBytes) {
      fail(line, "outputs", "no end of line within " + std::to_string(kMaxLineBytes) + " bytes");
    }
    read_buf.resize(read_buf.size() * 2);
  }
  for (;;) {
    const ssize_t n =
        ::read(from_plant.get(), read_buf.data() + read_end, read_buf.size() - read_end);
    if (n > 0) {
      read_end += static_cast<std::size_t>(n);
      return;
    }
    if (n == 0) {
      eof = true;
      return;
    }
    if (errno == EAGAIN) return;
    if (errno != EINTR) throw_errno("read from the plant");
  }
}

std::vector<Signal> ExternalPlant::Impl::parse_outputs(std::string_view line) {
  std::vector<Signal> named;
  std::string_view rest = line;
  for (std::string_view name = next_field(rest); !name.empty(); name = next_field(rest)) {
    const std::optional<Signal> s = signal_from_string(name);
    if (!s) {
      fail(1, "outputs",
           quote(name) + " is not a signal name (known: " + join(kAllSignals, ", ") + ")");
    }
    if (std::find(named.begin(), named.end(), *s) != named.end()) {
      fail(1, "outputs", quote(name) + " is named twice");
    }
    named.push_back(*s);
  }
  if (named.empty()) fail(1, "outputs", "the plant named no outputs");
  return named;
}

void ExternalPlant::Impl::parse_answer(const Answer& answer, std::size_t sample) {
  const auto [line, line_no] = answer;
  const std::size_t got = count_fields(line);
  if (got != outputs.size()) {
    fail(line_no, "outputs",
         "expected " + std::to_string(outputs.size()) +
             (outputs.size() == 1 ? " field" : " fields") + ", got " + std::to_string(got) + ": " +
             quote(line));
  }
  std::string_view rest = line;
  for (std::size_t j = 0; j < outputs.size(); ++j) {
    const std::string_view field = next_field(rest);
    const char* end = field.data() + field.size();
    double value = 0.0;
    const std::from_chars_result r = std::from_chars(field.data(), end, value);
    if (r.ec == std::errc::invalid_argument || r.ptr != end) {
      fail(line_no, std::string(to_string(outputs[j])), quote(field) + " is not a number");
    }
    if (r.ec == std::errc::result_out_of_range) {
      fail(line_no, std::string(to_string(outputs[j])), quote(field) + " is out of range");
    }
    if (!std::isfinite(value)) {
      fail(line_no, std::string(to_string(outputs[j])), quote(field) + " is not a finite number");
    }
    if (!dest[j].empty()) dest[j][sample] = value;
  }
}

void ExternalPlant::Impl::step(std::span<const double> tau, const OutputBlock& out) {
  if (failed) {
    throw std::logic_error("ExternalPlant::step: " + file + " failed; reset() starts it again");
  }
  for (const Signal s : kAllSignals) {
    const std::span<double> d = out.get(s);
    if (d.empty()) continue;
    if (std::find(outputs.begin(), outputs.end(), s) == outputs.end()) {
      throw std::logic_error("ExternalPlant::step: the plant does not provide " +
                             std::string(to_string(s)) + " (it names " + join(outputs, " ") + ")");
    }
    if (d.size() != tau.size()) {
      throw std::invalid_argument("ExternalPlant::step: " + std::string(to_string(s)) + " has " +
                                  std::to_string(d.size()) + " elements for " +
                                  std::to_string(tau.size()) + " torque samples");
    }
  }
  for (std::size_t i = 0; i < tau.size(); ++i) {
    if (!std::isfinite(tau[i])) {
      throw std::invalid_argument("ExternalPlant::step: tau[" + std::to_string(i) +
                                  "] is not finite");
    }
  }
  for (std::size_t j = 0; j < outputs.size(); ++j) dest[j] = out.get(outputs[j]);

  const SigpipeBlock block;
  const std::size_t first = answered;
  std::size_t sent = 0;  // samples of this block put into the write buffer
  const auto refill = [&] {
    char* const buf_end = write_buf.data() + write_buf.size();
    while (sent < tau.size() && write_end + kMaxRequestBytes <= write_buf.size()) {
      // std::to_chars without a format is frf::format_double's shortest round-trip text.
      const double t = static_cast<double>(first + sent) / options.sample_rate_hz;
      char* p = std::to_chars(write_buf.data() + write_end, buf_end, t).ptr;
      *p++ = ' ';
      p = std::to_chars(p, buf_end, tau[sent]).ptr;
      *p++ = '\n';
      write_end = static_cast<std::size_t>(p - write_buf.data());
      ++sent;
    }
  };
  try {
    for (std::size_t i = 0; i < tau.size(); ++i) {
      const std::size_t line_no = answered + 2;
      const std::string_view line = read_line(line_no, refill);
      if (i >= sent) {
        fail(line_no, "outputs",
             "an answer before sample " + std::to_string(answered) + " was sent: " + quote(line));
      }
      parse_answer({.line = line, .line_no = line_no}, i);
      ++answered;
    }
  } catch (...) {
    failed = true;
    stop(kExitGrace);
    throw;
  }
}

ExternalPlant::ExternalPlant(std::string command, const Options& options)
    : impl_(std::make_unique<Impl>(std::move(command), options)) {}

ExternalPlant::~ExternalPlant() = default;

std::vector<Signal> ExternalPlant::outputs() const { return impl_->outputs; }

double ExternalPlant::sample_rate_hz() const { return impl_->options.sample_rate_hz; }

const std::string& ExternalPlant::command() const { return impl_->command; }

void ExternalPlant::reset() {
  impl_->stop(kExitGrace);
  impl_->start(impl_->outputs);
}

void ExternalPlant::step(std::span<const double> tau, const OutputBlock& out) {
  impl_->step(tau, out);
}

}  // namespace frf
