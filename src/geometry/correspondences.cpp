#include "trafficloc/geometry/correspondences.hpp"

#include "trafficloc/core/error.hpp"

namespace trafficloc {

std::vector<GroupCorrespondence> group_correspondences(
    const std::vector<Eigen::Vector3f>& centres_world, const Intrinsics& K,
    const Pose& T_cam_world, const CorrespondenceOptions& options, const DepthMap* depth_map) {
  TL_CHECK(options.stride > 0 && options.fine_stride > 0,
           "group_correspondences: strides must be positive");
  const auto projected = project_points(centres_world, K, T_cam_world, options.projection);
  std::vector<std::uint8_t> visible(projected.size());
  if (depth_map) {
    visible = visible_in_depth_map(projected, K, *depth_map, options.depth_margin,
                                   options.depth_test);
  } else {
    for (std::size_t i = 0; i < projected.size(); ++i) visible[i] = projected[i].in_frustum;
  }
  const PatchGrid grid = PatchGrid::for_image(K.width, K.height, options.stride);
  std::vector<GroupCorrespondence> out;
  for (std::size_t i = 0; i < projected.size(); ++i) {
    if (!visible[i]) continue;
    GroupCorrespondence c;
    c.group = static_cast<std::uint32_t>(i);
    c.pixel = projected[i].pixel;
    c.depth = projected[i].depth;
    c.patch = grid.patch_of(c.pixel);
    if (!grid.contains(c.patch)) continue;  // cannot happen for pixels inside the image
    c.patch_index = grid.index(c.patch.x(), c.patch.y());
    c.fine_pixel = (c.pixel.array() + 0.5) / options.fine_stride - 0.5;
    out.push_back(c);
  }
  return out;
}

}  // namespace trafficloc
