#include "annloc/common/hash.h"

#include <gtest/gtest.h>

namespace annloc {
namespace {

// The reference vectors of the FNV authors' test suite.
TEST(Fnv1a64Test, MatchesTheReferenceVectors) {
  EXPECT_EQ(Fnv1a64Of(""), 0xcbf29ce484222325ull);
  EXPECT_EQ(Fnv1a64Of("a"), 0xaf63dc4c8601ec8cull);
  EXPECT_EQ(Fnv1a64Of("foobar"), 0x85944171f73967e8ull);
}

TEST(Fnv1a64Test, PiecesHashAsTheWhole) {
  Fnv1a64 h;
  h.Update("foo");
  h.Update("bar");
  EXPECT_EQ(h.value(), Fnv1a64Of("foobar"));
  Fnv1a64 u;
  u.UpdateU64(0x0807060504030201ull);
  EXPECT_EQ(u.value(), Fnv1a64Of("\x01\x02\x03\x04\x05\x06\x07\x08"));
}

}  // namespace
}  // namespace annloc
