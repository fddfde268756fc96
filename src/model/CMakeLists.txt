# The TrafficLoc network: config presets, encoders, fusion, heads.
trafficloc_add_module(model
  SOURCES config.cpp positional_encoding.cpp image_encoder.cpp point_encoder.cpp fusion.cpp
          trafficloc_net.cpp
  PUBLIC_LIBS trafficloc::nn trafficloc::geometry
  PRIVATE_LIBS trafficloc::io nlohmann_json::nlohmann_json)
