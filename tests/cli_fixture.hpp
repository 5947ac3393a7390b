// SPDX-License-Identifier: GPL-3.0-or-later
// A scratch folder per test and a way to run the frfkit binary in it (end-to-end CLI tests).
#pragma once

#include <sys/wait.h>
#include <unistd.h>  // getpid

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include <gtest/gtest.h>

#include "frf/frf.hpp"

namespace frfkit::test {

inline std::string slurp(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

struct CliRun {
  int status = -1;  // exit status, -1 if it did not exit normally
  std::string out;
  std::string err;
};

class CliTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = std::filesystem::temp_directory_path() /
           ("frfkit_cli_" +
            std::string(::testing::UnitTest::GetInstance()->current_test_suite()->name()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name() + "_" +
            std::to_string(getpid()));  // two suites (Release, ASan) may run at once
    std::filesystem::remove_all(dir_);
    std::filesystem::create_directories(dir_);
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }

  std::filesystem::path path(const std::string& name) const { return dir_ / name; }

  std::filesystem::path write(const std::string& name, const std::string& text) const {
    std::ofstream(path(name), std::ios::binary) << text;
    return path(name);
  }

  // Runs `frfkit ARGS` with stdout and stderr captured.
  CliRun run(const std::string& args) const {
    const std::string cmd = std::string(FRFKIT_CLI) + " " + args + " >" +
                            path("stdout.txt").string() + " 2>" + path("stderr.txt").string();
    const int rc = std::system(cmd.c_str());
    return {WIFEXITED(rc) ? WEXITSTATUS(rc) : -1, slurp(path("stdout.txt")),
            slurp(path("stderr.txt"))};
  }

  // `frfkit estimate LOG FLAGS` into frf.csv, which must succeed, read back.
  frf::Frf estimate(const std::filesystem::path& log, const std::string& flags) const {
    const CliRun r =
        run("estimate " + log.string() + " " + flags + " -o " + path("frf.csv").string());
    EXPECT_EQ(r.status, 0) << flags << "\n" << r.err;
    return frf::read_frf(path("frf.csv").string());
  }

  // Exit `status`, exactly this one line on stderr, and no output file.
  void expect_failure(const std::string& args, int status, const std::string& message) const {
    const CliRun r = run(args + " -o " + path("out.file").string());
    EXPECT_EQ(r.status, status) << args;
    EXPECT_EQ(r.err, message + "\n") << args;
    EXPECT_FALSE(std::filesystem::exists(path("out.file"))) << args;
    for (const auto& entry : std::filesystem::directory_iterator(dir_)) {
      EXPECT_EQ(entry.path().filename().string().find("out.file"), std::string::npos)
          << "left behind: " << entry.path();
    }
  }

  std::filesystem::path dir_;
};

}  // namespace frfkit::test
