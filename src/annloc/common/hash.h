#pragma once

// FNV-1a, 64 bit (Fowler, Noll and Vo; IETF draft-eastlake-fnv): the content
// hash of map identities, model files and selection cells. Not a
// cryptographic hash: it tells an edited or another file apart, it does not
// resist a forger.

#include <cstddef>
#include <cstdint>
#include <string_view>

namespace annloc {

class Fnv1a64 {
 public:
  // Adds n bytes at data, in order.
  void Update(const void* data, size_t n) {
    const auto* p = static_cast<const unsigned char*>(data);
    for (size_t i = 0; i < n; ++i) {
      h_ ^= p[i];
      h_ *= kPrime;
    }
  }
  void Update(std::string_view bytes) { Update(bytes.data(), bytes.size()); }
  // Adds v as 8 little-endian bytes, whatever the host's byte order.
  void UpdateU64(uint64_t v) {
    unsigned char b[8];
    for (int i = 0; i < 8; ++i) b[i] = static_cast<unsigned char>(v >> (8 * i));
    Update(b, 8);
  }
  uint64_t value() const { return h_; }

 private:
  static constexpr uint64_t kOffset = 0xcbf29ce484222325ull;
  static constexpr uint64_t kPrime = 0x100000001b3ull;
  uint64_t h_ = kOffset;
};

inline uint64_t Fnv1a64Of(std::string_view bytes) {
  Fnv1a64 h;
  h.Update(bytes);
  return h.value();
}

}  // namespace annloc
