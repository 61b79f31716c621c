// Uncertainty of evaluation figures: percentile bootstrap over conditions
// (and over seeds where a condition was measured under several). Torch-free,
// no file or model access.
#pragma once

#include <cstdint>
#include <functional>
#include <vector>

namespace ainb::ml {

// Resamples per interval: means and ratios, and the (costlier) FIDs.
constexpr int kBootstrapResamples = 1000;
constexpr int kFidBootstrapResamples = 200;
// A bin with fewer conditions than this is reported but never ranked.
constexpr int kMinConditionsToRank = 30;

struct Interval {
  double low = 0.0, high = 0.0;
  bool Overlaps(const Interval& o) const { return !(high < o.low || o.high < low); }
};

// The [(1 - level) / 2, (1 + level) / 2] percentiles of `values` (linear
// interpolation between order statistics, as numpy's default). Non-finite
// values are dropped; an empty input gives {NaN, NaN}.
Interval PercentileInterval(std::vector<double> values, double level = 0.95);

// The percentile interval of bootstrap `values` shifted by their bias
// estimate (their mean minus the full-sample `point`), floored at `floor`:
// for statistics that resampling with replacement inflates, as FID (a
// resample repeats whole conditions, so its covariance is noisier and its
// distance larger), where the plain percentiles can miss the point itself.
Interval BiasShiftedInterval(std::vector<double> values, double point, double level = 0.95, double floor = 0.0);

// Percentile bootstrap. `groups[c]` lists the units (indices into the
// caller's data) measured for condition c, one per seed. Each of `resamples`
// draws picks as many conditions as there are, with replacement, and for each
// drawn condition one of its units uniformly (the seed level of a two-level
// bootstrap); `statistic` maps the picked units to the figure. Deterministic
// for a given `seed`. Groups must be non-empty.
// The units each resample of BootstrapInterval picks (resamples x groups).
std::vector<std::vector<int>> BootstrapDraws(const std::vector<std::vector<int>>& groups, int resamples, uint64_t seed);
Interval BootstrapInterval(const std::vector<std::vector<int>>& groups, int resamples, uint64_t seed,
                           const std::function<double(const std::vector<int>& units)>& statistic,
                           double level = 0.95);

}  // namespace ainb::ml
