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

// Builds "PATH: message" (or just message when path is empty).
inline Error FileError(const std::string& path, const std::string& message) {
  return Error(path.empty() ? message : path + ": " + message);
}

}  // namespace ainb::motion
