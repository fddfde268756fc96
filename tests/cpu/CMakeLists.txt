trafficloc_add_test(test_parallel_for SOURCES test_parallel_for.cpp LIBS trafficloc::cpu LABELS "cpu")
