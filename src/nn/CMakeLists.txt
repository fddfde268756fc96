# Layers and the optimizer on top of the tensor ops.
trafficloc_add_module(nn
  SOURCES adam.cpp schedule.cpp layers.cpp
  PUBLIC_LIBS trafficloc::tensor)
