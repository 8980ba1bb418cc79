# sgcal_target_defaults(target): warnings, optional -Werror and sanitizers.
add_library(sgcal_options INTERFACE)
target_compile_options(sgcal_options INTERFACE
  -Wall -Wextra -Wpedantic -Wshadow -Wnon-virtual-dtor -Wold-style-cast
  -Wcast-align -Woverloaded-virtual -Wdouble-promotion
  -Wimplicit-fallthrough)
if(SGCAL_WERROR)
  target_compile_options(sgcal_options INTERFACE -Werror)
endif()
if(SGCAL_SANITIZE)
  target_compile_options(sgcal_options INTERFACE
    -fsanitize=address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer)
  target_link_options(sgcal_options INTERFACE -fsanitize=address,undefined)
endif()

function(sgcal_target_defaults target)
  target_link_libraries(${target} PRIVATE sgcal_options)
  target_include_directories(${target} PUBLIC ${PROJECT_SOURCE_DIR})
endfunction()
