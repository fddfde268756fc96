#pragma once
// Header checks done before a point cloud file reaches PCL: PCL's readers trust the header and
// crash on files that are not what they claim (random bytes, text, truncated data).
#include <string>

namespace trafficloc {

// Throws trafficloc::Error with a one-line message naming the problem.
void check_pcd_header(const std::string& path);
void check_ply_header(const std::string& path);

}  // namespace trafficloc
