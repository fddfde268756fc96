trafficloc_embed_shaders(shader_sources)
trafficloc_add_module(shaders SOURCES ${shader_sources})
