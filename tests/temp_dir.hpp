// SPDX-License-Identifier: GPL-3.0-or-later
// A fresh empty folder for a test, removed with everything in it at the end.
#pragma once

#include <cstdlib>  // mkdtemp (POSIX)
#include <filesystem>
#include <stdexcept>
#include <string>
#include <system_error>
#include <vector>

namespace frfkit::test {

class TempDir {
 public:
  TempDir() {
    std::string pattern = (std::filesystem::temp_directory_path() / "frfkit-test-XXXXXX").string();
    if (mkdtemp(pattern.data()) == nullptr) throw std::runtime_error("mkdtemp failed");
    path_ = pattern;
  }
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
  TempDir(TempDir&&) = delete;
  TempDir& operator=(TempDir&&) = delete;
  ~TempDir() {
    std::error_code ec;
    std::filesystem::remove_all(path_, ec);
  }

  std::string file(const std::string& name) const { return (path_ / name).string(); }

  /// Names of everything in the folder, hidden files included.
  std::vector<std::string> entries() const {
    std::vector<std::string> names;
    for (const auto& e : std::filesystem::directory_iterator(path_)) {
      names.push_back(e.path().filename());
    }
    return names;
  }

 private:
  std::filesystem::path path_;
};

}  // namespace frfkit::test
