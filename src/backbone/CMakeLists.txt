# Pretrained image backbones imported from other frameworks' files (TF.js graph models).
trafficloc_add_module(backbone
  SOURCES tfjs_graph.cpp tf_layers.cpp mobilenet_backbone.cpp
  PUBLIC_LIBS trafficloc::nn trafficloc::tensor
  PRIVATE_LIBS nlohmann_json::nlohmann_json)
