// Image files, written atomically (a temporary file in the same
// folder, then a rename), through OpenImageIO.
#pragma once

#include <cstdint>
#include <string>

#include <vector>

#include <Eigen/Core>

namespace sgcal {

struct ImageMetadata {
  Eigen::Matrix3d K = Eigen::Matrix3d::Identity();
  Eigen::Matrix4d T_camera_base = Eigen::Matrix4d::Identity();
  std::string description;  // e.g. the frame id
};

// One-channel integer image; the format follows the extension (.png, .tif/.tiff).
// bits <= 8 is stored as 8-bit, anything else as 16-bit (values as given).
void WriteGrayImage(const std::string& path, int width, int height, const std::vector<std::uint16_t>& values, int bits,
                    const ImageMetadata& metadata);

// Three-channel 8-bit RGB (PNG by the extension), e.g. overlays.
void WriteRgbImage(const std::string& path, int width, int height, const std::uint8_t* rgb);

// One-channel 32-bit float EXR with K ("sgcal:K") and the camera pose
// ("worldToCamera", the base frame being the world) in its header.
void WriteFloatExr(const std::string& path, int width, int height, const std::vector<float>& values,
                   const ImageMetadata& metadata);

// Limits on images sgcal reads (docs/limits.md).
inline constexpr int kMaxImageSide = 32768;                      // px
inline constexpr std::uint64_t kMaxImagePixels = 150'000'000;    // 150 Mpx
inline constexpr std::uint64_t kMaxImageFileBytes = 2ull << 30;  // 2 GiB
// Above 1 Mpx, at most this many pixels per byte of file: deflate packs at
// most ~1032 bytes, LZW ~2730 bytes into one, so a real image is far below it.
inline constexpr std::uint64_t kMaxImagePixelsPerFileByte = 4096;

// Reads an 8- or 16-bit image as grey levels: one channel as it is, a colour
// image (3 or 4 channels, alpha ignored) as its luma 0.299 R + 0.587 G +
// 0.114 B (ITU-R BT.601, as cv::COLOR_RGB2GRAY), rounded.
struct GrayImage {
  int width = 0, height = 0, bits = 8;
  std::vector<std::uint16_t> values;
};
GrayImage ReadGrayImage(const std::string& path);  // throws InputError naming the file

// K and T_camera_base from an EXR header written by WriteFloatExr, with the
// pixels; throws InputError naming the file when they are missing.
struct FloatImage {
  int width = 0, height = 0;
  std::vector<float> values;
  ImageMetadata metadata;
};
FloatImage ReadFloatExr(const std::string& path);

}  // namespace sgcal
