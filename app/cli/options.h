// Option validators shared by the CLI's subcommands.
#pragma once

#include <cmath>
#include <cstdlib>
#include <string>

#include <CLI/CLI.hpp>

namespace ainb::cli {

// Reads s as a finite number into v; else the reason, for a validator.
inline std::string ReadFinite(const std::string& s, double& v) {
  char* end = nullptr;
  v = std::strtod(s.c_str(), &end);
  if (s.empty() || *end != '\0' || !std::isfinite(v)) return "must be a finite number (got '" + s + "')";
  return "";
}

// A finite number in [lo, hi]: CLI11's Range lets NaN through (every
// comparison with NaN is false) and accepts inf where hi is inf.
inline CLI::Validator FiniteIn(double lo, double hi) {
  return CLI::Validator(
      [lo, hi](std::string& s) -> std::string {
        double v = 0.0;
        if (std::string e = ReadFinite(s, v); !e.empty()) return e;
        if (v < lo || v > hi) return "must be in [" + CLI::detail::to_string(lo) + ", " + CLI::detail::to_string(hi) + "] (got " + s + ")";
        return "";
      },
      "FINITE in [" + CLI::detail::to_string(lo) + ", " + CLI::detail::to_string(hi) + "]");
}

// A finite number > 0 (CLI11's PositiveNumber lets NaN and inf through).
inline CLI::Validator FinitePositive() {
  return CLI::Validator(
      [](std::string& s) -> std::string {
        double v = 0.0;
        if (std::string e = ReadFinite(s, v); !e.empty()) return e;
        return v > 0.0 ? "" : "must be > 0 (got " + s + ")";
      },
      "FINITE>0");
}

// A finite number >= 0: a weight, a time limit (0 = off).
inline CLI::Validator FiniteNonNegative() {
  CLI::Validator v = FiniteIn(0.0, HUGE_VAL);
  v.description("FINITE>=0");
  return v;
}

}  // namespace ainb::cli
