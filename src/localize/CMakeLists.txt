# The localization pipeline: tiles -> network -> matches -> multi-tile PnP -> verdict. It links
# no training code, no point cloud readers and no dataset code (the network's input preparation
# is in model/network_input.hpp; maps come in as points or as prepared map files), so the edge
# runtime (src/runtime) is built from it. `evaluation` runs it over a dataset's splits.
trafficloc_add_module(localize
  SOURCES localizer.cpp hypotheses.cpp pose_score.cpp guided_matching.cpp overlay.cpp map_file.cpp
  PUBLIC_LIBS trafficloc::model trafficloc::pose trafficloc::image_io
  PRIVATE_LIBS opencv_core opencv_imgproc nlohmann_json::nlohmann_json)
trafficloc_add_module(evaluation
  SOURCES evaluation.cpp pose_floor.cpp eval_comparison.cpp
  PUBLIC_LIBS trafficloc::localize trafficloc::io
  PRIVATE_LIBS opencv_core opencv_imgproc nlohmann_json::nlohmann_json)
