# The TrafficLoc network: config presets, encoders, fusion, heads.
trafficloc_add_module(model
  SOURCES config.cpp positional_encoding.cpp image_encoder.cpp point_encoder.cpp fusion.cpp
          refine_blocks.cpp trafficloc_net.cpp model_loading.cpp network_input.cpp model_directories.cpp
  PUBLIC_LIBS trafficloc::nn trafficloc::geometry trafficloc::backbone
  PRIVATE_LIBS trafficloc::image_io nlohmann_json::nlohmann_json)
target_compile_definitions(trafficloc_model PRIVATE TRAFFICLOC_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
