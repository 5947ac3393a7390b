// SPDX-License-Identifier: GPL-3.0-or-later
// SHA-256 against the FIPS 180-4 / NIST example vectors and the padding boundaries.
#include "match/sha256.hpp"

#include <fstream>
#include <string>

#include <gtest/gtest.h>

#include "frf/error.hpp"
#include "temp_dir.hpp"

namespace {

TEST(Sha256, EmptyMessage) {
  EXPECT_EQ(match::sha256_hex(""),
            "e3b0c44298fc1c149afbf4c8996fb92427ae41e4649b934ca495991b7852b855");
}

TEST(Sha256, Abc) {
  EXPECT_EQ(match::sha256_hex("abc"),
            "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
}

TEST(Sha256, The448BitMessageNeedsTwoBlocks) {
  EXPECT_EQ(match::sha256_hex("abcdbcdecdefdefgefghfghighijhijkijkljklmklmnlmnomnopnopq"),
            "248d6a61d20638b8e5c026930c3e6039a33ce45964ff2167f6ecedd419db06c1");
}

TEST(Sha256, The896BitMessage) {
  EXPECT_EQ(match::sha256_hex("abcdefghbcdefghicdefghijdefghijkefghijklfghijklmghijklmnhijklmno"
                              "ijklmnopjklmnopqklmnopqrlmnopqrsmnopqrstnopqrstu"),
            "cf5b16a778af8380036ce59e7b0492370b249b11e8f07a51afac45037afee9d1");
}

TEST(Sha256, AMillionAs) {
  EXPECT_EQ(match::sha256_hex(std::string(1000000, 'a')),
            "cdc76e5c9914fb9281a1c7e284d73e67f1809a48a497200e046d39ccc7112cd0");
}

TEST(Sha256, LengthsAroundThePaddingBoundaries) {
  // python3 -c "import hashlib; print(hashlib.sha256(b'a'*n).hexdigest())"
  const std::pair<std::size_t, const char*> cases[] = {
      {55, "9f4390f8d30c2dd92ec9f095b65e2b9ae9b0a925a5258e241c9f1e910f734318"},
      {56, "b35439a4ac6f0948b6d6f9e3c6af0f5f590ce20f1bde7090ef7970686ec6738a"},
      {63, "7d3e74a05d7db15bce4ad9ec0658ea98e3f06eeecf16b4c6fff2da457ddc2f34"},
      {64, "ffe054fe7ae0cb6dc65c3af9b61d5209f439851db43d0ba5997337df154668eb"},
      {65, "635361c48bb9eab14198e76ea8ab7f1a41685d6ad62aa9146d301d4f17eb0ae0"},
      {119, "31eba51c313a5c08226adf18d4a359cfdfd8d2e816b13f4af952f7ea6584dcfb"},
      {120, "2f3d335432c70b580af0e8e1b3674a7c020d683aa5f73aaaedfdc55af904c21c"},
  };
  for (const auto& [n, hex] : cases) EXPECT_EQ(match::sha256_hex(std::string(n, 'a')), hex) << n;
}

TEST(Sha256, UpdatesInPiecesGiveTheDigestOfTheWhole) {
  std::string message;
  for (int i = 0; i < 300; ++i) message += static_cast<char>(i * 37 % 256);
  const std::string whole = match::sha256_hex(message);
  for (std::size_t cut1 = 0; cut1 <= message.size(); cut1 += 7) {
    for (std::size_t cut2 = cut1; cut2 <= message.size(); cut2 += 29) {
      match::Sha256 h;
      const std::string_view m(message);
      h.update(m.substr(0, cut1));
      h.update(m.substr(cut1, cut2 - cut1));
      h.update(m.substr(cut2));
      ASSERT_EQ(h.hex(), whole) << "cuts at " << cut1 << " and " << cut2;
    }
  }
}

TEST(Sha256, FileDigestEqualsTheDigestOfItsBytes) {
  const frfkit::test::TempDir dir;
  std::string bytes(200000, '\0');
  for (std::size_t i = 0; i < bytes.size(); ++i) bytes[i] = static_cast<char>(i * 131 % 251);
  std::ofstream(dir.file("x.bin"), std::ios::binary) << bytes;
  EXPECT_EQ(match::sha256_file(dir.file("x.bin")), match::sha256_hex(bytes));
}

TEST(Sha256, MissingFileIsAnInputErrorNamingIt) {
  const frfkit::test::TempDir dir;
  const std::string path = dir.file("none.csv");
  try {
    match::sha256_file(path);
    FAIL() << "no error";
  } catch (const frf::InputError& e) {
    EXPECT_EQ(std::string(e.what()), path + ": file: cannot open: No such file or directory");
  }
}

}  // namespace
