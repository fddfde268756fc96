trafficloc_add_module(cpu
  SOURCES cpu_backend.cpp gemm_cpu.cpp parallel_for.cpp
  PUBLIC_LIBS trafficloc::core
  PRIVATE_LIBS Eigen3::Eigen Threads::Threads)
