// Error type shared by all of motion/: one readable message that names the
// file (when there is one) and the problem.
#pragma once

#include <stdexcept>
#include <string>

namespace ainb::motion {

// Thrown by importers, exporters and constructors that validate input.
// what() is a single line suitable for printing to a user as-is.
class Error : public std::runtime_error {
 public:
  explicit Error(const std::string& message) : std::runtime_error(message) {}
};

// Thrown by long work (sampling, a studio job) that was asked to stop: not
// a failure. Catch it by type, never by its text.
class Cancelled : public std::runtime_error {
 public:
  Cancelled() : std::runtime_error("cancelled") {}
};

// A message safe to print on a terminal: control bytes (from file names or
// file contents) shown as \xNN instead of being sent raw.
inline std::string PrintableText(const std::string& text) {
  static const char* const kHex = "0123456789abcdef";
  std::string out;
  for (const char ch : text) {
    const unsigned char c = static_cast<unsigned char>(ch);
    if (c < 0x20 || c == 0x7f) {
      out += "\\x";
      out += kHex[c >> 4];
      out += kHex[c & 15];
    } else {
      out += ch;
    }
  }
  return out;
}

// Builds "PATH: message" (or just message when path is empty).
inline Error FileError(const std::string& path, const std::string& message) {
  return Error(path.empty() ? message : path + ": " + message);
}

}  // namespace ainb::motion
