# Dataset format (JSON index files, PNG images, depth PNGs) and its loaders.
trafficloc_add_module(io
  SOURCES
    image_io.cpp
    image_resize.cpp
    dataset_format.cpp
    dataset.cpp
  PUBLIC_LIBS trafficloc::geometry Eigen3::Eigen
  PRIVATE_LIBS opencv_core opencv_imgproc opencv_imgcodecs nlohmann_json::nlohmann_json)
