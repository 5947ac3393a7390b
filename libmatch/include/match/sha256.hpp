// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>

namespace match {

/// SHA-256 (FIPS 180-4), for the `source.sha256` of a model file (docs/FORMATS.md §4): which log or
/// FRF the parameters came from.
///
/// ```cpp
/// match::Sha256 h;
/// h.update("first chunk");
/// h.update("second chunk");
/// const std::string hex = h.hex();  // 64 lower-case hex digits
/// ```
///
/// Streaming: O(n) time, O(1) memory; not constant-time (no secrets are hashed here).
class Sha256 {
 public:
  using Digest = std::array<std::uint8_t, 32>;

  /// Appends bytes to the message.
  void update(std::string_view bytes);
  /// The digest of everything appended; the object is finished and update() must not follow.
  Digest digest();
  /// digest() as 64 lower-case hex digits.
  std::string hex();

 private:
  void compress(const std::uint8_t* block);

  std::array<std::uint32_t, 8> h_{0x6a09e667, 0xbb67ae85, 0x3c6ef372, 0xa54ff53a,
                                  0x510e527f, 0x9b05688c, 0x1f83d9ab, 0x5be0cd19};
  std::array<std::uint8_t, 64> block_{};
  std::size_t used_ = 0;           // bytes in block_
  std::uint64_t length_bits_ = 0;  // message length so far
  bool finished_ = false;
};

/// The SHA-256 of `bytes` as 64 lower-case hex digits.
std::string sha256_hex(std::string_view bytes);

/// The SHA-256 of the file at `path` as 64 lower-case hex digits, read in 64 KiB chunks.
/// Throws frf::InputError(path, 0, "file", "cannot open: <strerror>") or "cannot read".
std::string sha256_file(const std::string& path);

}  // namespace match
