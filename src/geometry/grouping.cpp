#include "trafficloc/geometry/grouping.hpp"

#include <nanoflann.hpp>

#include "trafficloc/core/error.hpp"

namespace trafficloc {
namespace {

struct CentreAdaptor {
  const std::vector<Eigen::Vector3f>& pts;
  std::size_t kdtree_get_point_count() const { return pts.size(); }
  float kdtree_get_pt(std::size_t i, std::size_t dim) const { return pts[i][int(dim)]; }
  template <class Box>
  bool kdtree_get_bbox(Box&) const {
    return false;
  }
};

using CentreTree = nanoflann::KDTreeSingleIndexAdaptor<
    nanoflann::L2_Simple_Adaptor<float, CentreAdaptor>, CentreAdaptor, 3, std::uint32_t>;

void check_finite(const std::vector<Eigen::Vector3f>& pts, const char* what) {
  for (std::size_t i = 0; i < pts.size(); ++i)
    TL_CHECK(pts[i].allFinite(), "grouping: " << what << " " << i << " is not finite");
}

}  // namespace

PointGroups group_by_nearest_centre(const std::vector<Eigen::Vector3f>& points,
                                    const std::vector<Eigen::Vector3f>& centres) {
  TL_CHECK(!centres.empty(), "group_by_nearest_centre: no centres");
  check_finite(points, "point");
  check_finite(centres, "centre");
  CentreAdaptor adaptor{centres};
  CentreTree tree(3, adaptor, nanoflann::KDTreeSingleIndexAdaptorParams(10));
  PointGroups groups;
  groups.group_of_point.resize(points.size());
  groups.members.resize(centres.size());
  for (std::size_t i = 0; i < points.size(); ++i) {
    std::uint32_t nearest = 0;
    float dist2 = 0;
    tree.knnSearch(points[i].data(), 1, &nearest, &dist2);
    groups.group_of_point[i] = nearest;
    groups.members[nearest].push_back(static_cast<std::uint32_t>(i));
  }
  return groups;
}

std::vector<std::uint32_t> knn_of_centres(const std::vector<Eigen::Vector3f>& centres,
                                          std::size_t k) {
  TL_CHECK(k > 0 && k <= centres.size(), "knn_of_centres: k = " << k << " with "
                                                                << centres.size()
                                                                << " centres");
  check_finite(centres, "centre");
  CentreAdaptor adaptor{centres};
  CentreTree tree(3, adaptor, nanoflann::KDTreeSingleIndexAdaptorParams(10));
  std::vector<std::uint32_t> out(centres.size() * k);
  std::vector<std::uint32_t> idx(k);
  std::vector<float> dist2(k);
  for (std::size_t c = 0; c < centres.size(); ++c) {
    const std::size_t found = tree.knnSearch(centres[c].data(), k, idx.data(), dist2.data());
    TL_CHECK(found == k, "knn_of_centres: found " << found << " of " << k << " neighbours");
    // Put the centre itself first even when another centre coincides with it.
    for (std::size_t j = 1; j < k; ++j)
      if (idx[j] == c && dist2[j] == dist2[0]) std::swap(idx[0], idx[j]);
    std::copy(idx.begin(), idx.end(), out.begin() + static_cast<std::ptrdiff_t>(c * k));
  }
  return out;
}

std::vector<Eigen::Vector3f> gather_points(const std::vector<Eigen::Vector3f>& points,
                                           const std::vector<std::uint32_t>& indices) {
  std::vector<Eigen::Vector3f> out;
  out.reserve(indices.size());
  for (auto i : indices) {
    TL_CHECK(i < points.size(), "gather_points: index " << i << " out of range");
    out.push_back(points[i]);
  }
  return out;
}

}  // namespace trafficloc
