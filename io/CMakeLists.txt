# File formats and file I/O: JSON files (read, typed fields, atomic write),
# grey/RGB/EXR images (OpenImageIO; grey PNGs written by libpng), the dataset manifest and frame JSON, and
# observations. No OpenGL, no OpenCV: a lab reading real images needs this.
add_library(sgcal_io atomic_file.cc checksum.cc coco_rle.cc dataset_file.cc image_io.cc json_file.cc observations.cc output_dir.cc)
sgcal_target_defaults(sgcal_io)
# Debian 12's OpenImageIO CMake package refers to files it does not ship: use pkg-config.
find_package(PkgConfig REQUIRED)
find_package(OpenSSL REQUIRED COMPONENTS Crypto)
pkg_check_modules(OIIO REQUIRED IMPORTED_TARGET OpenImageIO)
# libpng and zlib directly for grey PNGs (Huffman-only coding, io/image_io.cc); OpenImageIO reads them.
find_package(PNG REQUIRED)
find_package(ZLIB REQUIRED)
target_link_libraries(sgcal_io PUBLIC sgcal_scenes nlohmann_json::nlohmann_json PRIVATE PkgConfig::OIIO OpenSSL::Crypto PNG::PNG ZLIB::ZLIB)
