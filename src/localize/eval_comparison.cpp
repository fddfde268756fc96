#include "trafficloc/localize/eval_comparison.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <fstream>
#include <map>
#include <random>
#include <set>
#include <utility>

#include "trafficloc/core/error.hpp"

namespace trafficloc::localize {
namespace {

std::vector<std::string> split_fields(const std::string& line) {
  std::vector<std::string> out;
  std::size_t start = 0;
  for (;;) {
    const std::size_t comma = line.find(',', start);
    out.push_back(line.substr(start, comma == std::string::npos ? std::string::npos : comma - start));
    if (comma == std::string::npos) return out;
    start = comma + 1;
  }
}

// The value at fraction q of the sorted values (linear between neighbours).
double percentile(std::vector<double> v, double q) {
  std::sort(v.begin(), v.end());
  const double at = q * double(v.size() - 1);
  const std::size_t lo = std::size_t(std::floor(at));
  const std::size_t hi = std::min(lo + 1, v.size() - 1);
  return v[lo] + (at - double(lo)) * (v[hi] - v[lo]);
}

// One error of the images with a pose, over a list of image indices (with repeats).
double median_over(const std::vector<const ImageErrorRow*>& rows, const std::vector<std::size_t>& picks,
                   double PoseErrors::*field) {
  std::vector<double> v;
  v.reserve(picks.size());
  for (std::size_t i : picks)
    if (rows[i]->errors) v.push_back((*rows[i]->errors).*field);
  return median_of(std::move(v));
}

MedianChange median_change(const std::vector<const ImageErrorRow*>& a, const std::vector<const ImageErrorRow*>& b,
                           double PoseErrors::*field, const ComparisonOptions& o) {
  std::vector<std::size_t> all(a.size());
  for (std::size_t i = 0; i < all.size(); ++i) all[i] = i;
  MedianChange m;
  m.a = median_over(a, all, field);
  m.b = median_over(b, all, field);
  m.change = m.b - m.a;
  std::mt19937_64 rng(o.seed);
  std::uniform_int_distribution<std::size_t> pick(0, a.size() - 1);
  std::vector<double> changes;
  std::vector<std::size_t> sample(a.size());
  for (int s = 0; s < o.bootstrap_samples; ++s) {
    for (std::size_t& i : sample) i = pick(rng);
    const double c = median_over(b, sample, field) - median_over(a, sample, field);
    if (std::isfinite(c)) changes.push_back(c);  // a resample may hold no pose in one run
  }
  if (!changes.empty()) {
    m.low = percentile(changes, 0.025);
    m.high = percentile(changes, 0.975);
  } else {
    m.low = m.high = std::nan("");
  }
  return m;
}

bool registered(const ImageErrorRow& r, const RecallThresholds& t) {
  return r.errors && r.errors->rre_euler_deg < t.max_rre_deg && r.errors->rte_m < t.max_rte_m;
}

}  // namespace

std::vector<ImageErrorRow> read_image_errors_csv(const std::string& path) {
  std::ifstream f(path);
  TL_CHECK(f, "cannot open " << path);
  std::string line;
  TL_CHECK(std::getline(f, line), path << ": empty file (expected eval's images_<split>.csv header)");
  const std::vector<std::string> header = split_fields(line);
  auto column = [&](const char* name) {
    const auto it = std::find(header.begin(), header.end(), name);
    TL_CHECK(it != header.end(), path << ": no column '" << name << "' (is this eval's images_<split>.csv?)");
    return std::size_t(it - header.begin());
  };
  const std::size_t c_inter = column("intersection"), c_image = column("image"), c_ok = column("ok"),
                    c_rre = column("rre_euler_deg"), c_geo = column("rre_geodesic_deg"), c_rte = column("rte_m"),
                    c_centre = column("centre_error_m");
  std::vector<ImageErrorRow> rows;
  std::set<std::pair<std::string, int>> seen;
  for (int line_no = 2; std::getline(f, line); ++line_no) {
    if (line.empty()) continue;
    const std::vector<std::string> fields = split_fields(line);
    TL_CHECK(fields.size() >= header.size(),
             path << ":" << line_no << ": " << fields.size() << " fields, the header has " << header.size());
    auto number = [&](std::size_t c) {
      double v = 0;
      const std::string& s = fields[c];
      const auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
      TL_CHECK(ec == std::errc() && end == s.data() + s.size() && std::isfinite(v),
               path << ":" << line_no << ": '" << s << "' in column '" << header[c] << "' is not a finite number");
      return v;
    };
    ImageErrorRow r;
    r.intersection = fields[c_inter];
    r.image = int(number(c_image));
    TL_CHECK(seen.insert({r.intersection, r.image}).second,
             path << ":" << line_no << ": image " << r.intersection << " " << r.image << " listed twice");
    if (fields[c_ok] == "1")
      r.errors = PoseErrors{number(c_rre), number(c_geo), number(c_rte), number(c_centre)};
    else
      TL_CHECK(fields[c_ok] == "0", path << ":" << line_no << ": column 'ok' is '" << fields[c_ok] << "', not 0 or 1");
    rows.push_back(std::move(r));
  }
  return rows;
}

EvalComparison compare_evaluations(const std::vector<ImageErrorRow>& a, const std::vector<ImageErrorRow>& b,
                                   const ComparisonOptions& o) {
  TL_CHECK(o.bootstrap_samples >= 1, "compare_evaluations: bootstrap_samples must be >= 1");
  std::map<std::pair<std::string, int>, const ImageErrorRow*> in_b;
  for (const ImageErrorRow& r : b) in_b[{r.intersection, r.image}] = &r;
  std::vector<const ImageErrorRow*> pa, pb;  // the common images, paired
  EvalComparison c;
  for (const ImageErrorRow& r : a) {
    const auto it = in_b.find({r.intersection, r.image});
    if (it == in_b.end()) {
      ++c.only_in_a;
      continue;
    }
    pa.push_back(&r);
    pb.push_back(it->second);
  }
  c.images = int(pa.size());
  c.only_in_b = int(b.size()) - c.images;
  TL_CHECK(c.images > 0, "the two evaluations have no image in common");

  int reg_a = 0, reg_b = 0;
  std::vector<double> d_rre, d_rte;
  for (std::size_t i = 0; i < pa.size(); ++i) {
    const bool ra = registered(*pa[i], o.thresholds), rb = registered(*pb[i], o.thresholds);
    reg_a += ra;
    reg_b += rb;
    c.registered_only_a += ra && !rb;
    c.registered_only_b += rb && !ra;
    if (!pa[i]->errors || !pb[i]->errors) continue;
    const double dr = pb[i]->errors->rre_euler_deg - pa[i]->errors->rre_euler_deg;
    const double dt = pb[i]->errors->rte_m - pa[i]->errors->rte_m;
    d_rre.push_back(dr);
    d_rte.push_back(dt);
    if (std::abs(dr) <= o.unchanged_tolerance && std::abs(dt) <= o.unchanged_tolerance)
      ++c.unchanged;
    else if (dr < 0)
      ++c.better;
    else
      ++c.worse;
  }
  c.recall_a = double(reg_a) / c.images;
  c.recall_b = double(reg_b) / c.images;
  c.with_pose_in_both = int(d_rre.size());
  auto per_image = [](const std::vector<double>& d) {
    std::vector<double> size(d.size());
    std::transform(d.begin(), d.end(), size.begin(), [](double x) { return std::abs(x); });
    return PerImageChange{median_of(d), median_of(size)};
  };
  c.rre_per_image = per_image(d_rre);
  c.rte_per_image = per_image(d_rte);
  c.rre = median_change(pa, pb, &PoseErrors::rre_euler_deg, o);
  c.rte = median_change(pa, pb, &PoseErrors::rte_m, o);
  return c;
}

}  // namespace trafficloc::localize
