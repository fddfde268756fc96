trafficloc_add_test(test_pose
  SOURCES
    test_pnp.cpp
    test_focal.cpp
    test_metrics.cpp
    test_p3p.cpp
    test_ransac.cpp
    test_dense.cpp
    test_camera_prior.cpp
  LIBS trafficloc::pose nlohmann_json::nlohmann_json
  LABELS pose)
