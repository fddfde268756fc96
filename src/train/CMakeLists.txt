# Training: host losses with analytic gradients, sample preparation, the step, the trainer.
trafficloc_add_module(train
  SOURCES losses.cpp training_sample.cpp train_step.cpp trainer.cpp curves.cpp grad_clip.cpp colour_jitter.cpp camera_augmentation.cpp
  PUBLIC_LIBS trafficloc::model trafficloc::io trafficloc::geometry Eigen3::Eigen
  PRIVATE_LIBS nlohmann_json::nlohmann_json opencv_core opencv_imgproc)
