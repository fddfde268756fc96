# The localization pipeline: tiles -> network -> matches -> multi-tile PnP -> verdict. It links
# no training code (the network's input preparation is in model/network_input.hpp).
trafficloc_add_module(localize
  SOURCES localizer.cpp hypotheses.cpp pose_score.cpp guided_matching.cpp overlay.cpp evaluation.cpp map_file.cpp
  PUBLIC_LIBS trafficloc::model trafficloc::pose trafficloc::io
  PRIVATE_LIBS opencv_core opencv_imgproc nlohmann_json::nlohmann_json)
