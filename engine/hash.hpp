#pragma once
// A content hash for identifying inputs (scenarios, problem files) in datasets and results, and
// controllers in the sweep's memo and in dataset headers (experiments/controller_fingerprint.hpp):
// 64-bit FNV-1a, as 16 lowercase hex digits. Not cryptographic; it tells versions apart.
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <string>
#include <string_view>

namespace engine {

// FNV-1a 64 fed piece by piece. Words are fed as their 8 bytes from the least significant, so a
// digest does not depend on the machine's byte order.
struct Fnv1a {
  std::uint64_t value = 0xcbf29ce484222325ULL;
  void add_byte(unsigned char c) {
    value ^= c;
    value *= 0x100000001b3ULL;
  }
  void add(std::string_view bytes) {
    for (unsigned char c : bytes) add_byte(c);
  }
  void add_word(std::uint64_t word) {
    for (int i = 0; i < 8; ++i) add_byte(static_cast<unsigned char>((word >> (8 * i)) & 0xffU));
  }
  void add_double(double x) {  // its bits: -0.0 differs from 0.0
    std::uint64_t bits;
    std::memcpy(&bits, &x, sizeof bits);
    add_word(bits);
  }
};

// 16 lowercase hex digits.
inline std::string hex64(std::uint64_t h) {
  char text[17];
  std::snprintf(text, sizeof text, "%016llx", static_cast<unsigned long long>(h));
  return text;
}

inline std::string fnv1a_hex(std::string_view bytes) {
  Fnv1a h;
  h.add(bytes);
  return hex64(h.value);
}

}  // namespace engine
