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
  # Eigen takes malloc as 16-byte aligned on 64-bit glibc, except under
  # AddressSanitizer (__SANITIZE_ADDRESS__), where it over-allocates and
  # stores an offset ("handmade" aligned malloc). Ceres and OpenCV are not
  # sanitized, so the same inline Eigen allocator would exist in both forms:
  # a GEMM buffer malloc'ed by one and freed by the other read 8 bytes before
  # the block (heap-buffer-overflow in handmade_aligned_free, seen in
  # CalibrateBundleAdjustment). ASan's malloc is 16-byte aligned too, so the
  # sanitized build keeps the unsanitized libraries' choice.
  target_compile_definitions(sgcal_options INTERFACE EIGEN_MALLOC_ALREADY_ALIGNED=1)
endif()

function(sgcal_target_defaults target)
  target_link_libraries(${target} PRIVATE sgcal_options)
  target_include_directories(${target} PUBLIC ${PROJECT_SOURCE_DIR})
endfunction()
