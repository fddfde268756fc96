# Synthetic intersections: world styles, procedural scenes, Embree ray casting, the LiDAR map
# drive, the camera renderer, the capture protocol and the dataset generator.
find_package(embree 3 REQUIRED)
trafficloc_add_module(sim
  SOURCES
    material.cpp
    mesh.cpp
    world_style.cpp
    intersection_scene.cpp
    road_builder.cpp
    building_builder.cpp
    street_furniture.cpp
    objects.cpp
    ray_caster.cpp
    shading.cpp
    renderer.cpp
    look.cpp
    lidar.cpp
    capture_protocol.cpp
    tile_association.cpp
    dataset_generator.cpp
    preview.cpp
  PUBLIC_LIBS trafficloc::io trafficloc::geometry Eigen3::Eigen
  PRIVATE_LIBS embree Threads::Threads opencv_core opencv_imgproc nlohmann_json::nlohmann_json)
