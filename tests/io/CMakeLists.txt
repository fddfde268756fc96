trafficloc_add_test(test_io
  SOURCES
    test_image_io.cpp
    test_dataset_format.cpp
    test_camera_effects.cpp
  LIBS trafficloc::io nlohmann_json::nlohmann_json
  LABELS io)
