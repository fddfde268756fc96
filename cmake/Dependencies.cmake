# Dependencies shared by several modules. Heavy ones that a single module needs (PCL, Embree)
# are found in that module's own CMakeLists.txt so the others do not pay for them.
find_package(Threads REQUIRED)
find_package(Vulkan REQUIRED)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(nlohmann_json 3 REQUIRED)
find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs calib3d)

find_program(GLSLANG_VALIDATOR glslangValidator REQUIRED)
