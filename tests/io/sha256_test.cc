// SHA-256 of the gain sets' provenance against known answers: the FIPS 180-2
// vectors, and messages whose lengths straddle the padding's boundaries
// (55 bytes fit one block with the length, 56 need a second; 63 and 64 fill
// the first block), digests computed with coreutils' sha256sum.
#include "io/sha256.h"

#include <gtest/gtest.h>

#include <string>

namespace fassmc {
namespace {

TEST(Sha256Test, FipsVectors) {
  EXPECT_EQ(Sha256Hex("abc"), "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
  EXPECT_EQ(Sha256Hex(""), "e3b0c44298fc1c149afbf4c8996fb92427ae41e4649b934ca495991b7852b855");
  EXPECT_EQ(Sha256Hex("abcdbcdecdefdefgefghfghighijhijkijkljklmklmnlmnomnopnopq"),
            "248d6a61d20638b8e5c026930c3e6039a33ce45964ff2167f6ecedd419db06c1");
  EXPECT_EQ(Sha256Hex(std::string(1000000, 'a')), "cdc76e5c9914fb9281a1c7e284d73e67f1809a48a497200e046d39ccc7112cd0");
}

TEST(Sha256Test, MessagesAtThePaddingBoundaries) {
  // head -c N /dev/zero | tr '\0' a | sha256sum
  EXPECT_EQ(Sha256Hex(std::string(55, 'a')), "9f4390f8d30c2dd92ec9f095b65e2b9ae9b0a925a5258e241c9f1e910f734318");
  EXPECT_EQ(Sha256Hex(std::string(56, 'a')), "b35439a4ac6f0948b6d6f9e3c6af0f5f590ce20f1bde7090ef7970686ec6738a");
  EXPECT_EQ(Sha256Hex(std::string(63, 'a')), "7d3e74a05d7db15bce4ad9ec0658ea98e3f06eeecf16b4c6fff2da457ddc2f34");
  EXPECT_EQ(Sha256Hex(std::string(64, 'a')), "ffe054fe7ae0cb6dc65c3af9b61d5209f439851db43d0ba5997337df154668eb");
}

TEST(Sha256Test, EveryByteValueCounts) {
  // Bytes 0x00 ... 0xff: a char above 0x7f is a byte, not a negative number.
  std::string all;
  for (int b = 0; b < 256; ++b) all += static_cast<char>(b);
  EXPECT_EQ(Sha256Hex(all), "40aff2e9d2d8922e47afd4648e6967497158785fbd1da870e7110266bf944880");
  // Negative control: one bit changed changes the digest.
  std::string flipped = all;
  flipped[100] ^= 1;
  EXPECT_NE(Sha256Hex(flipped), Sha256Hex(all));
}

}  // namespace
}  // namespace fassmc
