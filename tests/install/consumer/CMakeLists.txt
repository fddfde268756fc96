# A consumer of the installed edge runtime: find_package(trafficloc) and one target.
cmake_minimum_required(VERSION 3.22)
project(trafficloc_consumer LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 20)
find_package(trafficloc 0.1 REQUIRED)
add_executable(consumer consumer.cpp)
target_link_libraries(consumer PRIVATE trafficloc::runtime)
