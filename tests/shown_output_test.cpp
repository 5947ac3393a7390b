// SPDX-License-Identifier: GPL-3.0-or-later
// What the README and notebooks_export show a command printing is what it prints today: the
// `frfkit demo` summary, the worked `frfkit identify`, and `frfkit reproduce-thesis` (the thesis's
// Tables 4.1–4.3, notebooks_export/reproduce_thesis.txt). Each shown block starts with the
// command as `$ …`; the lines after it must equal the command's stderr line for line.
#include <gtest/gtest.h>

#include <filesystem>
#include <sstream>
#include <string>
#include <vector>

#include "cli_fixture.hpp"

namespace {

using frfkit::test::CliTest;

const std::filesystem::path kRoot = std::filesystem::path(FRFKIT_DATASETS) / "..";

std::vector<std::string> lines_of(const std::string& text) {
  std::vector<std::string> out;
  std::istringstream in(text);
  for (std::string l; std::getline(in, l);) out.push_back(l);
  return out;
}

// The lines of README.md's ```text block after `<!-- marker -->`.
std::vector<std::string> readme_block(const std::string& marker) {
  const std::string readme = frfkit::test::slurp(kRoot / "README.md");
  const std::string begin = "<!-- " + marker + " -->\n```text\n";
  const std::size_t a = readme.find(begin);
  if (a == std::string::npos) return {};
  const std::size_t b = readme.find("```\n", a + begin.size());
  if (b == std::string::npos) return {};
  return lines_of(readme.substr(a + begin.size(), b - a - begin.size()));
}

std::string replaced(std::string text, const std::string& from, const std::string& to) {
  for (std::size_t at = 0; (at = text.find(from, at)) != std::string::npos; at += to.size()) {
    text.replace(at, from.size(), to);
  }
  return text;
}

void expect_shown(const std::vector<std::string>& shown, const std::string& printed,
                  const std::string& where) {
  const std::vector<std::string> now = lines_of(printed);
  ASSERT_EQ(shown.size(), now.size()) << where << " shows another number of lines; today:\n"
                                      << printed;
  for (std::size_t i = 0; i < now.size(); ++i) {
    EXPECT_EQ(shown[i], now[i]) << where << ", line " << i + 1 << " after the command";
  }
}

class ShownOutput : public CliTest {};

TEST_F(ShownOutput, TheReadmesDemoSummary) {
  std::vector<std::string> shown = readme_block("demo-output");
  ASSERT_FALSE(shown.empty()) << "README.md lacks the demo's output block";
  ASSERT_EQ(shown.front(), "$ build/apps/frfkit demo");
  shown.erase(shown.begin());
  const frfkit::test::CliRun r = run("demo --out " + path("frfkit-demo").string());
  ASSERT_EQ(r.status, 0) << r.err;
  // The README shows the default --out; the test wrote elsewhere.
  expect_shown(shown, replaced(r.err, path("frfkit-demo").string(), "frfkit-demo"),
               "README's demo block");
}

TEST_F(ShownOutput, TheReadmesWorkedIdentify) {
  std::vector<std::string> shown = readme_block("identify-output");
  ASSERT_FALSE(shown.empty()) << "README.md lacks the worked identify's output block";
  const std::string prompt = "$ frfkit identify datasets/";
  ASSERT_EQ(shown.front().rfind(prompt, 0), 0U) << shown.front();
  ASSERT_EQ(shown.front().substr(shown.front().size() - 20), " -o drive_model.json");
  // The command as shown, on the repository's datasets/, writing into the test's folder.
  std::string args = shown.front().substr(2 + std::string("frfkit ").size());
  args = replaced(args, "datasets/", (kRoot / "datasets").string() + "/");
  args = replaced(args, "drive_model.json", path("drive_model.json").string());
  shown.erase(shown.begin());
  const frfkit::test::CliRun r = run(args);
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_TRUE(std::filesystem::exists(path("drive_model.json")));
  std::string printed = replaced(r.err, path("drive_model.json").string(), "drive_model.json");
  printed = replaced(printed, (kRoot / "datasets").string() + "/", "datasets/");
  expect_shown(shown, printed, "README's identify block");
}

TEST_F(ShownOutput, TheBundledReproduceThesisExport) {
  std::vector<std::string> shown =
      lines_of(frfkit::test::slurp(kRoot / "notebooks_export" / "reproduce_thesis.txt"));
  ASSERT_FALSE(shown.empty());
  ASSERT_EQ(shown.front(), "$ frfkit reproduce-thesis");
  shown.erase(shown.begin());
  const frfkit::test::CliRun r = run("reproduce-thesis");
  ASSERT_EQ(r.status, 0) << r.err;
  expect_shown(shown, r.err, "notebooks_export/reproduce_thesis.txt");
}

}  // namespace
