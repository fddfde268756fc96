#pragma once
// The results table: one row per split, as Markdown (for people) or JSON (for tools).
#include <string>
#include <vector>

#include "trafficloc/pose/metrics.hpp"

namespace trafficloc {

// v with `digits` digits after the point ("%.*f"), the numbers of the tables.
std::string format_fixed(double v, int digits);

std::string results_table_markdown(const std::vector<SplitSummary>& splits);
std::string results_table_json(const std::vector<SplitSummary>& splits);

// Writes Markdown for .md and JSON for .json; throws trafficloc::Error otherwise or on failure.
void write_results_table(const std::string& path, const std::vector<SplitSummary>& splits);

}  // namespace trafficloc
