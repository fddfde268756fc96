trafficloc_add_module(cpu
  SOURCES cpu_backend.cpp gemm_cpu.cpp
  PUBLIC_LIBS trafficloc::core
  PRIVATE_LIBS Eigen3::Eigen OpenMP::OpenMP_CXX)
