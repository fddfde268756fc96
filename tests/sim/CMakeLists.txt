trafficloc_add_test(test_sim
  SOURCES
    test_capture_protocol.cpp
    test_scene.cpp
    test_lidar.cpp
    test_renderer.cpp
    test_tile_association.cpp
    test_generator.cpp
    test_look.cpp
  LIBS trafficloc::sim trafficloc::io trafficloc::geometry nlohmann_json::nlohmann_json
  LABELS sim)
