trafficloc_add_test(test_geometry
  SOURCES
    test_point_cloud_io.cpp
    test_voxel_downsample.cpp
    test_tiling.cpp
    test_projection.cpp
    test_fps_grouping.cpp
    test_ground_truth.cpp
  LIBS trafficloc::geometry trafficloc::geometry_io ${OpenCV_LIBS}
  LABELS geometry)
