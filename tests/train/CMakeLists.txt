trafficloc_add_test(test_train
  SOURCES train_fixture.cpp test_overfit.cpp test_losses.cpp
  LIBS trafficloc::train trafficloc::sim trafficloc::cpu trafficloc::vk)
