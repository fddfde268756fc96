# Two modules: image_io (image files and resizing, OpenCV: the edge runtime links it) and io
# (datasets: their index, records and maps, which need the point cloud readers).
trafficloc_add_module(image_io
  SOURCES image_io.cpp image_resize.cpp camera_effects.cpp
  PUBLIC_LIBS Eigen3::Eigen trafficloc::core
  PRIVATE_LIBS opencv_core opencv_imgproc opencv_imgcodecs)
trafficloc_add_module(io
  SOURCES dataset_format.cpp dataset.cpp
  PUBLIC_LIBS trafficloc::image_io trafficloc::geometry_io Eigen3::Eigen
  PRIVATE_LIBS opencv_core opencv_imgproc opencv_imgcodecs nlohmann_json::nlohmann_json)
