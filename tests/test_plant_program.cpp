// SPDX-License-Identifier: GPL-3.0-or-later
// An external plant for the docs/FORMATS.md §9 protocol tests: the thesis two-mass plant
// (J_m 6e-3, J_g 30e-3, k_g 5, d_g 30e-3) sampled with a zero-order hold, one sample per
// line, answering `acc_m pos_m vel_m pos_l`. It checks that t_k = k / fs exactly (exit
// status 4 otherwise). One flag makes it misbehave:
//
//   --bad-count          answers "1 2 3" (one field too few) to sample 5
//   --bad-number         answers "1 abc 3 4" to sample 3
//   --not-finite         answers "1 2 nan 4" to sample 1
//   --exit-early         exits with status 3 when it is sent sample 4
//   --hang               stops answering at sample 2 (and reads on until its input ends)
//   --bad-outputs        names the outputs "acc_m torque"
//   --duplicate-outputs  names the outputs "acc_m pos_m acc_m"
//   --extra-line         answers sample 0 twice, in one write
//   --acc-only           names and answers acc_m alone
#include <array>
#include <charconv>
#include <cstddef>
#include <iostream>
#include <optional>
#include <span>
#include <string>
#include <string_view>

#include "frf/chain.hpp"
#include "frf/error.hpp"
#include "frf/lti_plant.hpp"

namespace {

enum class Mode {
  normal,
  bad_count,
  bad_number,
  not_finite,
  exit_early,
  hang,
  bad_outputs,
  duplicate_outputs,
  extra_line,
  acc_only,
};

struct Flag {
  std::string_view name;
  Mode mode;
};

constexpr std::array<Flag, 9> kFlags = {{
    {"--bad-count", Mode::bad_count},
    {"--bad-number", Mode::bad_number},
    {"--not-finite", Mode::not_finite},
    {"--exit-early", Mode::exit_early},
    {"--hang", Mode::hang},
    {"--bad-outputs", Mode::bad_outputs},
    {"--duplicate-outputs", Mode::duplicate_outputs},
    {"--extra-line", Mode::extra_line},
    {"--acc-only", Mode::acc_only},
}};

std::optional<Mode> mode_from_args(std::span<char* const> args) {
  if (args.empty()) return Mode::normal;
  if (args.size() > 1) return std::nullopt;
  for (const Flag& flag : kFlags) {
    if (flag.name == args[0]) return flag.mode;
  }
  return std::nullopt;
}

std::optional<double> parse_number(std::string_view text) {
  double value = 0.0;
  const auto [ptr, ec] = std::from_chars(text.data(), text.data() + text.size(), value);
  if (ec != std::errc() || ptr != text.data() + text.size()) return std::nullopt;
  return value;
}

int complain(std::string_view message) {
  std::cerr << "test_plant_program: " << message << '\n';
  return 2;
}

std::string_view outputs_line(Mode mode) {
  switch (mode) {
    case Mode::bad_outputs:
      return "acc_m torque";
    case Mode::duplicate_outputs:
      return "acc_m pos_m acc_m";
    case Mode::acc_only:
      return "acc_m";
    default:
      return "acc_m pos_m vel_m pos_l";
  }
}

}  // namespace

int main(int argc, char** argv) {
  const std::optional<Mode> parsed =
      mode_from_args(std::span<char* const>(argv, static_cast<std::size_t>(argc)).subspan(1));
  if (!parsed) return complain("usage: test_plant_program [--bad-count|--bad-number|...]");
  const Mode mode = *parsed;

  std::ios::sync_with_stdio(false);
  std::string line;
  constexpr std::string_view kMagic = "frfkit.plant/1 ";
  if (!std::getline(std::cin, line) || !line.starts_with(kMagic)) {
    return complain("expected the header 'frfkit.plant/1 <sample_rate_hz>'");
  }
  const std::optional<double> fs = parse_number(std::string_view(line).substr(kMagic.size()));
  if (!fs || !(*fs > 0.0)) return complain("bad sample rate in the header: " + line);

  std::cout << outputs_line(mode) << '\n' << std::flush;
  if (mode == Mode::bad_outputs || mode == Mode::duplicate_outputs) return 0;

  frf::LtiPlant plant(frf::decoupled_state_space(frf::two_mass_chain(
                          {.J_m = 6e-3, .J_g = 30e-3, .k_g = 5.0, .d_g = 30e-3})),
                      frf::kChainOutputs, {.sample_rate_hz = *fs, .hold = frf::Hold::zoh});
  std::array<double, 1> tau{};
  std::array<double, 1> pos_m{};
  std::array<double, 1> vel_m{};
  std::array<double, 1> acc_m{};
  std::array<double, 1> pos_l{};
  for (std::size_t k = 0; std::getline(std::cin, line); ++k) {
    const std::size_t space = line.find(' ');
    const std::optional<double> t = parse_number(std::string_view(line).substr(0, space));
    const std::optional<double> u = space == std::string::npos
                                        ? std::nullopt
                                        : parse_number(std::string_view(line).substr(space + 1));
    if (!t || !u) return complain("expected 't_k tau_k', got '" + line + "'");
    if (*t != static_cast<double>(k) / *fs) {
      std::cerr << "test_plant_program: sample " << k << " has t = " << line << '\n';
      return 4;
    }
    if (mode == Mode::exit_early && k == 4) return 3;
    if (mode == Mode::hang && k >= 2) continue;

    tau[0] = *u;
    plant.step(tau, {.pos_m = pos_m, .vel_m = vel_m, .acc_m = acc_m, .pos_l = pos_l});
    std::string answer;
    if (mode == Mode::bad_count && k == 5) {
      answer = "1 2 3";
    } else if (mode == Mode::bad_number && k == 3) {
      answer = "1 abc 3 4";
    } else if (mode == Mode::not_finite && k == 1) {
      answer = "1 2 nan 4";
    } else if (mode == Mode::acc_only) {
      answer = frf::format_double(acc_m[0]);
    } else {
      answer = frf::format_double(acc_m[0]) + ' ' + frf::format_double(pos_m[0]) + ' ' +
               frf::format_double(vel_m[0]) + ' ' + frf::format_double(pos_l[0]);
    }
    if (mode == Mode::extra_line && k == 0) answer += '\n' + answer;
    std::cout << answer << '\n' << std::flush;
  }
  return 0;
}
