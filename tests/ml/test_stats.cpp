// ml/stats.h: percentile intervals and the two-level bootstrap.
#include <gtest/gtest.h>

#include <cmath>

#include "ml/stats.h"

using namespace ainb::ml;

namespace {
double MeanOf(const std::vector<double>& x, const std::vector<int>& units) {
  double s = 0.0;
  for (int u : units) s += x[static_cast<size_t>(u)];
  return s / units.size();
}
}  // namespace

TEST(Stats, PercentilesInterpolateLikeNumpy) {
  std::vector<double> v;
  for (int i = 100; i >= 0; --i) v.push_back(i);  // order must not matter
  const Interval in = PercentileInterval(v);
  EXPECT_NEAR(in.low, 2.5, 1e-9);
  EXPECT_NEAR(in.high, 97.5, 1e-9);
  const Interval mid = PercentileInterval({1.0, 2.0, NAN, 3.0, INFINITY}, 0.0);  // non-finite dropped
  EXPECT_DOUBLE_EQ(mid.low, 2.0);
  EXPECT_DOUBLE_EQ(mid.high, 2.0);
  EXPECT_TRUE(std::isnan(PercentileInterval({}).low));
  EXPECT_TRUE((Interval{0, 1}).Overlaps({1, 2}));
  EXPECT_FALSE((Interval{0, 1}).Overlaps({1.5, 2}));
}

TEST(Stats, BootstrapOfAMeanMatchesTheNormalApproximation) {
  // x = 0..99: mean 49.5, population sd sqrt((100^2 - 1) / 12) = 28.866, so
  // the 95% interval of the mean is about 49.5 +- 1.96 x 2.8866 = [43.84, 55.16].
  std::vector<double> x;
  std::vector<std::vector<int>> groups;
  for (int i = 0; i < 100; ++i) {
    x.push_back(i);
    groups.push_back({i});
  }
  const Interval in = BootstrapInterval(groups, 4000, 7, [&](const std::vector<int>& u) { return MeanOf(x, u); });
  EXPECT_NEAR(in.low, 43.84, 0.8);
  EXPECT_NEAR(in.high, 55.16, 0.8);
  // Deterministic for a seed; another seed differs a little.
  const Interval again = BootstrapInterval(groups, 4000, 7, [&](const std::vector<int>& u) { return MeanOf(x, u); });
  EXPECT_EQ(in.low, again.low);
  EXPECT_EQ(in.high, again.high);
  const Interval other = BootstrapInterval(groups, 4000, 8, [&](const std::vector<int>& u) { return MeanOf(x, u); });
  EXPECT_NE(in.low, other.low);
}

TEST(Stats, SeedsWidenTheIntervalWhenTheyDisagree) {
  // 50 conditions, each measured under 2 seeds. With equal values per seed,
  // the seed level adds nothing; with values c - 20 and c + 20 it adds
  // variance 20^2 / 50 to the mean: width grows from ~2 x 1.96 x 14.43 / 7.07
  // (8.0) to ~2 x 1.96 x sqrt(14.43^2 + 20^2) / 7.07 (13.7).
  for (double d : {0.0, 20.0}) {
    std::vector<double> x;
    std::vector<std::vector<int>> groups;
    for (int c = 0; c < 50; ++c) {
      groups.push_back({static_cast<int>(x.size()), static_cast<int>(x.size()) + 1});
      x.push_back(c - d);
      x.push_back(c + d);
    }
    const Interval in = BootstrapInterval(groups, 4000, 3, [&](const std::vector<int>& u) { return MeanOf(x, u); });
    EXPECT_NEAR(in.high - in.low, d == 0.0 ? 8.0 : 13.7, 1.2) << "d = " << d;
    EXPECT_NEAR(0.5 * (in.low + in.high), 24.5, 1.0);
  }
}

TEST(Stats, BiasShiftedIntervalCentresOnThePoint) {
  // Resamples that run 2 above the point on average: the interval moves
  // down by 2 (and never below the floor).
  std::vector<double> v;
  for (int i = 0; i <= 100; ++i) v.push_back(2.0 + i * 0.04);  // 2..6, mean 4
  const Interval in = BiasShiftedInterval(v, 2.0);
  EXPECT_NEAR(in.low, 2.1 - 2.0, 1e-9);
  EXPECT_NEAR(in.high, 5.9 - 2.0, 1e-9);
  const Interval floored = BiasShiftedInterval(v, 0.5);
  EXPECT_DOUBLE_EQ(floored.low, 0.0);
  EXPECT_TRUE(std::isnan(BiasShiftedInterval({}, 1.0).low));
}

TEST(Stats, DrawsPickOneUnitOfEachDrawnCondition) {
  const std::vector<std::vector<int>> groups = {{0, 1, 2}, {3}, {4, 5}};
  const auto draws = BootstrapDraws(groups, 50, 1);
  ASSERT_EQ(draws.size(), 50u);
  for (const auto& d : draws) {
    ASSERT_EQ(d.size(), 3u);
    for (int u : d) EXPECT_TRUE(u >= 0 && u <= 5);
  }
  EXPECT_THROW(BootstrapDraws({{0}, {}}, 5, 1), std::exception);
}
