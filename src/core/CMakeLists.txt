trafficloc_add_module(core SOURCES gemm.cpp half.cpp)
