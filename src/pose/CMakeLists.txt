# Pose estimation from 2D-3D matches (PnP-RANSAC, LM, unknown focal, several tiles) and the
# evaluation metrics. OpenCV stays inside the .cpp files.
trafficloc_add_module(pose
  SOURCES
    pose_estimate.cpp
    match_checks.cpp
    absolute_pose_estimator.cpp
    pnp_ransac.cpp
    refine.cpp
    focal_search.cpp
    multi_tile.cpp
    camera_prior.cpp
    pose_hypotheses.cpp
    metrics.cpp
    results_table.cpp
    synthetic.cpp
    p3p.cpp
    opencv_baseline.cpp
  PUBLIC_LIBS Eigen3::Eigen trafficloc::core trafficloc::geometry
  PRIVATE_LIBS ${OpenCV_LIBS} nlohmann_json::nlohmann_json)
