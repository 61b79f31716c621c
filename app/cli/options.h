// Option validators shared by the CLI's subcommands.
#pragma once

#include <cmath>
#include <string>

#include <CLI/CLI.hpp>

namespace ainb::cli {

// A finite number in [lo, hi]: CLI11's Range lets NaN through (every
// comparison with NaN is false) and accepts inf where hi is inf.
inline CLI::Validator FiniteIn(double lo, double hi) {
  return CLI::Validator(
      [lo, hi](std::string& s) -> std::string {
        char* end = nullptr;
        const double v = std::strtod(s.c_str(), &end);
        if (s.empty() || *end != '\0' || !std::isfinite(v)) return "must be a finite number (got '" + s + "')";
        if (v < lo || v > hi) return "must be in [" + CLI::detail::to_string(lo) + ", " + CLI::detail::to_string(hi) + "] (got " + s + ")";
        return "";
      },
      "FINITE in [" + CLI::detail::to_string(lo) + ", " + CLI::detail::to_string(hi) + "]");
}

}  // namespace ainb::cli
