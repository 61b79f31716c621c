// Binary records of the tool's own files (the dataset cache, exported
// training data): a writer appending plain values, length-prefixed strings
// and vectors in the machine's (little-endian) byte order, and a reader that
// checks every length against what is left, so a damaged or hostile file is
// an Error naming it, never a read past the end or a huge allocation.
#pragma once

#include <cstdint>
#include <cstring>
#include <string>
#include <vector>

#include "motion/error.h"

namespace ainb::motion {

struct ByteWriter {
  std::string buf;
  template <typename T> void Put(const T& v) { buf.append(reinterpret_cast<const char*>(&v), sizeof(T)); }
  // u32 length, then the bytes.
  void Str(const std::string& s) {
    Put<uint32_t>(static_cast<uint32_t>(s.size()));
    buf += s;
  }
  // u64 count, then the elements.
  template <typename T> void Vec(const std::vector<T>& v) {
    Put<uint64_t>(v.size());
    buf.append(reinterpret_cast<const char*>(v.data()), v.size() * sizeof(T));
  }
};

struct ByteReader {
  const std::string& buf;
  std::string what;  // the file, for errors
  size_t pos = 0;

  // Throws unless n more bytes are there.
  void Need(uint64_t n) const {
    if (n > buf.size() - pos) Truncated();
  }
  [[noreturn]] void Truncated() const {
    throw FileError(what, "truncated (at byte " + std::to_string(pos) + " of " + std::to_string(buf.size()) + ")");
  }
  template <typename T> T Get() {
    Need(sizeof(T));
    T v;
    std::memcpy(&v, buf.data() + pos, sizeof(T));
    pos += sizeof(T);
    return v;
  }
  std::string Str(uint32_t max_length = UINT32_MAX) {
    const uint32_t n = Get<uint32_t>();
    if (n > max_length) throw FileError(what, "a string of " + std::to_string(n) + " bytes (at most " + std::to_string(max_length) + ")");
    Need(n);
    std::string s = buf.substr(pos, n);
    pos += n;
    return s;
  }
  template <typename T> std::vector<T> Vec() {
    const uint64_t n = Get<uint64_t>();
    if (n > (buf.size() - pos) / sizeof(T)) Truncated();
    std::vector<T> v(static_cast<size_t>(n));
    if (n) std::memcpy(v.data(), buf.data() + pos, static_cast<size_t>(n) * sizeof(T));
    pos += static_cast<size_t>(n) * sizeof(T);
    return v;
  }
};

}  // namespace ainb::motion
