# The layer rule (docs/architecture.md), checked when CMake configures:
#   scenes <- io <- {render, vision, calib} <- pipeline
# Each part's library may link only the sgcal libraries listed here; in
# particular vision and calib never link render, so a lab calibrating a real
# platform builds them without OpenGL (SGCAL_BUILD_RENDER=OFF).
# tests/check_layers.sh checks the #include lines the same way.
set(SGCAL_LAYER_sgcal_scenes "")
set(SGCAL_LAYER_sgcal_io "sgcal_scenes")
set(SGCAL_LAYER_sgcal_render "sgcal_scenes;sgcal_io")
set(SGCAL_LAYER_sgcal_vision "sgcal_scenes;sgcal_io")
set(SGCAL_LAYER_sgcal_calib "sgcal_scenes;sgcal_io")
foreach(target sgcal_scenes sgcal_io sgcal_render sgcal_vision sgcal_calib)
  if(NOT TARGET ${target})
    continue()
  endif()
  get_target_property(links ${target} LINK_LIBRARIES)
  foreach(lib IN LISTS links)
    string(REGEX REPLACE "^\\$<LINK_ONLY:(.*)>$" "\\1" lib "${lib}")
    if(lib MATCHES "^sgcal_" AND NOT lib STREQUAL "sgcal_options" AND NOT lib IN_LIST SGCAL_LAYER_${target})
      message(FATAL_ERROR "Layer rule broken: ${target} links ${lib}; it may link only: ${SGCAL_LAYER_${target}} "
                          "(cmake/SgcalLayers.cmake, docs/architecture.md)")
    endif()
  endforeach()
endforeach()
