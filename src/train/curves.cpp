#include "trafficloc/train/curves.hpp"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>

#include "trafficloc/core/error.hpp"
#include "trafficloc/io/image.hpp"

namespace trafficloc::train {

void plot_training_curves(const std::string& log_csv, const std::string& png) {
  std::ifstream in(log_csv);
  TL_CHECK(in, "cannot read " << log_csv);
  std::string line;
  std::getline(in, line);
  std::vector<std::string> names;
  {
    std::stringstream s(line);
    for (std::string w; std::getline(s, w, ',');) names.push_back(w);
  }
  const std::vector<std::string> terms = {"gal", "frustum", "coarse", "dta", "fine_ce", "fine_l2"};
  std::vector<int> cols;
  for (const auto& t : terms) cols.push_back(int(std::find(names.begin(), names.end(), t) - names.begin()));
  std::vector<double> steps;
  std::vector<std::vector<double>> values(terms.size());
  while (std::getline(in, line)) {
    std::vector<double> row;
    std::stringstream s(line);
    for (std::string w; std::getline(s, w, ',');) row.push_back(w.empty() ? 0.0 : std::atof(w.c_str()));
    if (row.size() < names.size() - 1) continue;
    steps.push_back(row[0]);
    for (std::size_t t = 0; t < terms.size(); ++t) values[t].push_back(cols[t] < int(row.size()) ? row[cols[t]] : 0.0);
  }
  TL_CHECK(!steps.empty(), log_csv << " has no rows");
  const int w = 900, h = 420, m = 50;
  cv::Mat img(h + 2 * m, w + 2 * m + 120, CV_8UC3, cv::Scalar(255, 255, 255));
  cv::rectangle(img, cv::Rect(m, m, w, h), cv::Scalar(0, 0, 0), 1);
  const cv::Scalar colours[] = {{200, 60, 30}, {30, 120, 220}, {40, 160, 60}, {150, 60, 180}, {90, 90, 90}, {0, 160, 160}};
  const double smax = steps.back();
  for (std::size_t t = 0; t < terms.size(); ++t) {
    if (values[t].empty() || values[t][0] <= 0) continue;
    // A running mean over 25 rows (500 steps) shows the trend through the per-pair noise.
    std::vector<cv::Point> pts;
    double acc = 0;
    for (std::size_t i = 0; i < values[t].size(); ++i) {
      acc += values[t][i];
      if (i >= 25) acc -= values[t][i - 25];
      const double mean = acc / double(std::min<std::size_t>(i + 1, 25));
      const double rel = std::clamp(mean / values[t][0], 0.0, 1.2);
      pts.push_back({m + int(w * steps[i] / smax), m + h - int(h * rel / 1.2)});
    }
    cv::polylines(img, pts, false, colours[t], 2, cv::LINE_AA);
    cv::putText(img, terms[t], {m + w + 10, m + 20 + 20 * int(t)}, cv::FONT_HERSHEY_SIMPLEX, 0.5, colours[t], 1, cv::LINE_AA);
  }
  for (int g = 0; g <= 4; ++g) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.0f", smax * g / 4);
    cv::putText(img, buf, {m + g * w / 4 - 15, m + h + 18}, cv::FONT_HERSHEY_SIMPLEX, 0.4, cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
    std::snprintf(buf, sizeof buf, "%.1f", 1.2 * g / 4);
    cv::putText(img, buf, {m - 30, m + h - g * h / 4 + 4}, cv::FONT_HERSHEY_SIMPLEX, 0.4, cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
  }
  cv::putText(img, "steps", {m + w / 2 - 20, m + h + 38}, cv::FONT_HERSHEY_SIMPLEX, 0.5, cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
  cv::putText(img, "loss / first value (running mean of 500 steps)", {m, m - 15}, cv::FONT_HERSHEY_SIMPLEX, 0.5,
              cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
  RgbImage out(img.cols, img.rows);
  std::copy(img.data, img.data + out.rgb.size(), out.rgb.begin());
  write_png(png, out);
}

}  // namespace trafficloc::train
