# Layers and the optimizer on top of the tensor ops.
trafficloc_add_module(nn
  SOURCES adam.cpp schedule.cpp module.cpp layers.cpp model_file.cpp checkpoint.cpp
  PUBLIC_LIBS trafficloc::tensor
  PRIVATE_LIBS nlohmann_json::nlohmann_json)
