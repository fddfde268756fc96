trafficloc_add_test(test_geometry
  SOURCES
    test_point_cloud_io.cpp
    test_voxel_downsample.cpp
    test_tiling.cpp
    test_projection.cpp
  LIBS trafficloc::geometry ${OpenCV_LIBS}
  LABELS geometry)
