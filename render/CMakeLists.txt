add_library(sgcal_render
  gl_api.cc
  gl_context.cc
  leg_projection.cc
  renderer.cc
  scene_mesh.cc
  shaders.cc)
sgcal_target_defaults(sgcal_render)
target_link_libraries(sgcal_render PUBLIC sgcal_scenes PRIVATE ${CMAKE_DL_LIBS})
