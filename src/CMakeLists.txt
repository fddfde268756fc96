# One folder per module (core, vk, cpu, geometry, pose, ...), each with its own CMakeLists.txt
# calling trafficloc_add_module().
trafficloc_add_subfolders()
