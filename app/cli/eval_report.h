// report.md of `ainb eval`: the metrics.json figures with their 95%
// intervals, significance marks against the main method, bins too small to
// rank, and the departures from the paper. No files, no plots.
#pragma once

#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace ainb::cli {

// The methods `--methods` may name, in table order.
const std::vector<std::string>& EvalMethods();
// Row order in tables and plots: each method, then its "_lock" row.
const std::vector<std::string>& EvalMethodOrder();

struct ReportInfo {
  std::string command_line;
  double seconds = 0.0;
  int threads = 1;
  std::string image_prefix;  // prepended to each plot's file name in links
};

// "value [low, high]" for a metrics.json cell, formatted for its metric.
std::string CellWithInterval(const nlohmann::json& cell, const std::string& metric);
// Whether two cells' intervals for `metric` are disjoint (both present).
bool SignificantlyDifferent(const nlohmann::json& a, const nlohmann::json& b, const std::string& metric);

std::string EvalReport(const nlohmann::json& result, const ReportInfo& info);

}  // namespace ainb::cli
