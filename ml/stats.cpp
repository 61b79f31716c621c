#include "ml/stats.h"

#include <algorithm>
#include <cmath>
#include <random>

#include "motion/error.h"

namespace ainb::ml {

Interval PercentileInterval(std::vector<double> v, double level) {
  v.erase(std::remove_if(v.begin(), v.end(), [](double x) { return !std::isfinite(x); }), v.end());
  if (v.empty()) return {NAN, NAN};
  std::sort(v.begin(), v.end());
  auto at = [&](double q) {
    const double pos = q * static_cast<double>(v.size() - 1);
    const size_t i = static_cast<size_t>(std::floor(pos));
    const size_t j = std::min(i + 1, v.size() - 1);
    return v[i] + (v[j] - v[i]) * (pos - static_cast<double>(i));
  };
  return {at((1.0 - level) / 2.0), at((1.0 + level) / 2.0)};
}

Interval BiasShiftedInterval(std::vector<double> values, double point, double level, double floor) {
  double sum = 0.0;
  int n = 0;
  for (double v : values)
    if (std::isfinite(v)) sum += v, ++n;
  if (n == 0 || !std::isfinite(point)) return {NAN, NAN};
  const double bias = sum / n - point;
  const Interval p = PercentileInterval(std::move(values), level);
  return {std::max(floor, p.low - bias), std::max(floor, p.high - bias)};
}

std::vector<std::vector<int>> BootstrapDraws(const std::vector<std::vector<int>>& groups, int resamples, uint64_t seed) {
  for (const auto& g : groups)
    if (g.empty()) throw motion::Error("bootstrap: a condition without measurements");
  std::vector<std::vector<int>> draws;
  if (groups.empty()) return draws;
  std::mt19937_64 rng(seed);
  std::uniform_int_distribution<size_t> pick_condition(0, groups.size() - 1);
  for (int b = 0; b < resamples; ++b) {
    std::vector<int> units(groups.size());
    for (size_t k = 0; k < groups.size(); ++k) {
      const std::vector<int>& g = groups[pick_condition(rng)];
      units[k] = g.size() == 1 ? g[0] : g[std::uniform_int_distribution<size_t>(0, g.size() - 1)(rng)];
    }
    draws.push_back(std::move(units));
  }
  return draws;
}

Interval BootstrapInterval(const std::vector<std::vector<int>>& groups, int resamples, uint64_t seed,
                           const std::function<double(const std::vector<int>&)>& statistic, double level) {
  if (groups.empty()) return {NAN, NAN};
  std::vector<double> values;
  for (const std::vector<int>& units : BootstrapDraws(groups, resamples, seed)) values.push_back(statistic(units));
  return PercentileInterval(std::move(values), level);
}

}  // namespace ainb::ml
