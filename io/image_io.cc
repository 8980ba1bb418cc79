#include "io/image_io.h"

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <csetjmp>
#include <cmath>
#include <cstring>
#include <fstream>
#include <cstdio>
#include <filesystem>
#include <memory>

#include <OpenImageIO/imageio.h>
#include <png.h>
#include <zlib.h>
#include <fmt/format.h>

#include "io/atomic_file.h"
#include "scenes/errors.h"

namespace sgcal {
namespace {

namespace fs = std::filesystem;
namespace oiio = OIIO;

void Write(const std::string& path, const oiio::ImageSpec& spec, const void* data) {
  const std::string tmp = TemporaryPathBeside(path);
  auto out = oiio::ImageOutput::create(path);  // the format from the real extension
  if (!out) throw RunError(fmt::format("{}: no image writer for this extension ({})", path, oiio::geterror()));
  if (!out->open(tmp, spec) || !out->write_image(spec.format, data) || !out->close()) {
    const std::string why = out->geterror();
    std::error_code ec;
    fs::remove(tmp, ec);
    throw RunError(fmt::format("{}: cannot write the image ({})", path, why));
  }
  CommitTemporary(tmp, path);
}

// A grey PNG (8- or 16-bit) by libpng itself, for the one setting OpenImageIO
// does not pass on: zlib's Huffman-only strategy. Sensor noise leaves deflate
// almost no repeated strings to find, so on a noisy 1024x768 frame with the
// Sub filter Huffman coding alone takes 5 ms and 313 kB, against 8.4 ms and
// 371 kB for level 1's string matching. The chunks are those OpenImageIO
// writes (IHDR, tEXt Description and Software, IDAT, IEND) but its oFFs of
// (0, 0), the default. false with libpng's message in `why` on failure.
bool WriteGrayPng(const std::string& path, int width, int height, int bit_depth, const void* data,
                  const std::string& description, std::string* why) {
  std::FILE* file = std::fopen(path.c_str(), "wb");
  if (!file) {
    *why = std::strerror(errno);
    return false;
  }
  static thread_local char message[256];
  message[0] = 0;
  png_structp png = png_create_write_struct(
      PNG_LIBPNG_VER_STRING, nullptr,
      [](png_structp p, png_const_charp m) {
        std::snprintf(message, sizeof(message), "%s", m);
        png_longjmp(p, 1);
      },
      [](png_structp, png_const_charp) {});
  png_infop info = png ? png_create_info_struct(png) : nullptr;
  // Everything libpng may jump out of lies below setjmp, with no C++ object in scope.
  if (!png || !info || setjmp(png_jmpbuf(png))) {
    *why = message[0] ? message : "libpng failed";
    png_destroy_write_struct(&png, &info);
    std::fclose(file);
    return false;
  }
  png_init_io(png, file);
  png_set_IHDR(png, info, static_cast<png_uint_32>(width), static_cast<png_uint_32>(height), bit_depth,
               PNG_COLOR_TYPE_GRAY, PNG_INTERLACE_NONE, PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
  png_set_filter(png, PNG_FILTER_TYPE_BASE, PNG_FILTER_SUB);
  png_set_compression_level(png, 1);
  png_set_compression_strategy(png, Z_HUFFMAN_ONLY);
  png_text text[2] = {};
  text[0].compression = text[1].compression = PNG_TEXT_COMPRESSION_NONE;
  text[0].key = const_cast<char*>("Description");
  text[0].text = const_cast<char*>(description.c_str());
  text[1].key = const_cast<char*>("Software");
  text[1].text = const_cast<char*>("sgcal");
  png_set_text(png, info, description.empty() ? text + 1 : text, description.empty() ? 1 : 2);
  png_write_info(png, info);
  if (bit_depth == 16) png_set_swap(png);  // host order (little-endian) to PNG's big-endian samples
  const size_t row_bytes = static_cast<size_t>(width) * static_cast<size_t>(bit_depth / 8);
  for (int v = 0; v < height; ++v)
    png_write_row(png, static_cast<png_const_bytep>(data) + static_cast<size_t>(v) * row_bytes);
  png_write_end(png, nullptr);
  png_destroy_write_struct(&png, &info);
  if (std::fclose(file) != 0) {
    *why = std::strerror(errno);
    return false;
  }
  return true;
}

// WriteGrayPng through a temporary file beside `path`, committed when complete.
void WriteGrayPngFile(const std::string& path, int width, int height, int bit_depth, const void* data,
                      const std::string& description) {
  const std::string tmp = TemporaryPathBeside(path);
  std::string why;
  if (!WriteGrayPng(tmp, width, height, bit_depth, data, description, &why)) {
    std::error_code ec;
    fs::remove(tmp, ec);
    throw RunError(fmt::format("{}: cannot write the image ({})", path, why));
  }
  CommitTemporary(tmp, path);
}

bool IsPng(const std::string& path) {
  std::string ext = fs::path(path).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return ext == ".png";
}

void AddMetadata(oiio::ImageSpec& spec, const ImageMetadata& m) {
  float K[9], T[16];
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) K[3 * r + c] = static_cast<float>(m.K(r, c));
  // OpenImageIO matrices are row-vector convention (p' = p M): store the transpose.
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c) T[4 * r + c] = static_cast<float>(m.T_camera_base(c, r));
  spec.attribute("sgcal:K", oiio::TypeMatrix33, K);
  spec.attribute("worldToCamera", oiio::TypeMatrix44, T);
  if (!m.description.empty()) spec.attribute("ImageDescription", m.description);
  spec.attribute("Software", "sgcal");
  // A fixed capture date: OpenImageIO would stamp the current time, and the
  // same scene and seed must give the same bytes.
  spec.attribute("DateTime", "2000:01:01 00:00:00");
}

}  // namespace

void WriteGrayImage(const std::string& path, int width, int height, const std::vector<std::uint16_t>& values, int bits,
                    const ImageMetadata& metadata) {
  SGCAL_CHECK(values.size() == static_cast<size_t>(width) * static_cast<size_t>(height), "image size mismatch");
  if (bits <= 8) {
    std::vector<std::uint8_t> v8(values.size());
    for (size_t i = 0; i < values.size(); ++i) v8[i] = static_cast<std::uint8_t>(std::min<std::uint16_t>(values[i], 255));
    if (bits == 8 && IsPng(path)) return WriteGrayPngFile(path, width, height, 8, v8.data(), metadata.description);
    oiio::ImageSpec spec(width, height, 1, oiio::TypeDesc::UINT8);
    spec.attribute("oiio:BitsPerSample", bits);
    // zlib level 1 with the Sub filter on every row: on a noisy 1024x768 frame 11 ms and 371 kB, against
    // 26 ms / 354 kB at level 3 with libpng's adaptive filter and 86 ms / 337 kB at the default level 6.
    spec.attribute("png:compressionLevel", 1);
    spec.attribute("png:filter", 16);  // PNG_FILTER_SUB
    spec.attribute("ImageDescription", metadata.description);
    spec.attribute("Software", "sgcal");
    Write(path, spec, v8.data());
  } else {
    if (IsPng(path)) return WriteGrayPngFile(path, width, height, 16, values.data(), metadata.description);
    oiio::ImageSpec spec(width, height, 1, oiio::TypeDesc::UINT16);
    spec.attribute("png:compressionLevel", 1);
    spec.attribute("png:filter", 16);
    spec.attribute("ImageDescription", metadata.description);
    spec.attribute("Software", "sgcal");
    Write(path, spec, values.data());
  }
}

void WriteRgbImage(const std::string& path, int width, int height, const std::uint8_t* rgb) {
  oiio::ImageSpec spec(width, height, 3, oiio::TypeDesc::UINT8);
  spec.attribute("png:compressionLevel", 3);
  spec.attribute("Software", "sgcal");
  Write(path, spec, rgb);
}

void WriteFloatExr(const std::string& path, int width, int height, const std::vector<float>& values,
                   const ImageMetadata& metadata) {
  oiio::ImageSpec spec(width, height, 1, oiio::TypeDesc::FLOAT);
  spec.channelnames = {"Y"};
  spec.attribute("compression", "zip");
  AddMetadata(spec, metadata);
  Write(path, spec, values.data());
}

namespace {

// A PNG's chunk structure, before libpng sees it: every chunk length must fit
// in what is left of the file (libpng would otherwise allocate what a corrupt
// length claims, up to 2 GB for a file of a few bytes).
void CheckPngChunks(const std::string& path, std::uintmax_t file_size) {
  std::ifstream in(path, std::ios::binary);
  unsigned char sig[8] = {};
  in.read(reinterpret_cast<char*>(sig), 8);
  static const unsigned char kPng[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
  if (in.gcount() != 8 || std::memcmp(sig, kPng, 8) != 0) return;  // not a PNG: OpenImageIO decides
  std::uintmax_t pos = 8;
  for (int chunks = 0; chunks < 1000000; ++chunks) {
    unsigned char head[8] = {};
    in.read(reinterpret_cast<char*>(head), 8);
    if (in.gcount() != 8) throw InputError(fmt::format("{}: truncated or corrupt image (PNG without IEND)", path));
    const std::uintmax_t length = (std::uintmax_t{head[0]} << 24) | (std::uintmax_t{head[1]} << 16) |
                                  (std::uintmax_t{head[2]} << 8) | std::uintmax_t{head[3]};
    pos += 8;
    if (length > 0x7fffffffu || length + 4 > file_size - std::min(pos, file_size))
      throw InputError(fmt::format("{}: truncated or corrupt image (a PNG chunk of {} bytes at byte {} runs past the "
                                   "end of the file)",
                                   path, length, pos - 8));
    if (std::memcmp(head + 4, "IEND", 4) == 0) return;
    pos += length + 4;
    in.seekg(static_cast<std::streamoff>(pos));
  }
  throw InputError(fmt::format("{}: corrupt image (more than a million PNG chunks)", path));
}

// An image file that is a regular file, and a header whose size sgcal accepts
// (docs/limits.md), before any pixel is read.
std::unique_ptr<oiio::ImageInput> OpenImage(const std::string& path) {
  std::error_code ec;
  if (!fs::exists(path, ec)) throw InputError(fmt::format("{}: cannot read the image (no such file)", path));
  if (!fs::is_regular_file(path, ec)) throw InputError(fmt::format("{}: not a regular file (expected an image)", path));
  const std::uintmax_t file_size = fs::file_size(path, ec);
  if (file_size > kMaxImageFileBytes)
    throw InputError(fmt::format("{}: more than {} bytes (docs/limits.md)", path, kMaxImageFileBytes));
  CheckPngChunks(path, file_size);
  auto in = oiio::ImageInput::open(path);
  if (!in) throw InputError(fmt::format("{}: cannot read the image ({})", path, oiio::geterror()));
  const oiio::ImageSpec& spec = in->spec();
  const std::uint64_t pixels = static_cast<std::uint64_t>(std::max(spec.width, 0)) * static_cast<std::uint64_t>(std::max(spec.height, 0));
  if (spec.width < 1 || spec.height < 1 || spec.width > kMaxImageSide || spec.height > kMaxImageSide ||
      pixels > kMaxImagePixels || spec.nchannels < 1 || spec.nchannels > 4 || spec.depth > 1)
    throw InputError(fmt::format("{}: field 'size': expected a 2-D image of at most {}x{} px, {} Mpx and 4 channels, "
                                 "got {}x{}x{} px, {} channels",
                                 path, kMaxImageSide, kMaxImageSide, kMaxImagePixels / 1000000, spec.width, spec.height,
                                 spec.depth, spec.nchannels));
  // A header that promises far more pixels than the file can code: OpenImageIO
  // would decode a cut-short TIFF as black, 123 Mpx from 196 bytes (fuzz
  // finding tiff_strips_past_eof_read_as_black_123mpx.tif).
  if (pixels > kMaxImagePixelsPerFileByte * file_size + (1u << 20))
    throw InputError(fmt::format("{}: field 'size': the header declares {}x{} px in a file of {} bytes; expected at "
                                 "most {} px per byte (no lossless coding packs more): the file is cut short or corrupt",
                                 path, spec.width, spec.height, file_size, kMaxImagePixelsPerFileByte));
  return in;
}

}  // namespace

GrayImage ReadGrayImage(const std::string& path) {
  auto in = OpenImage(path);
  const oiio::ImageSpec& spec = in->spec();
  GrayImage img;
  img.width = spec.width;
  img.height = spec.height;
  img.bits = spec.format == oiio::TypeDesc::UINT8 ? 8 : 16;
  const size_t pixels = static_cast<size_t>(img.width) * static_cast<size_t>(img.height);
  if (spec.nchannels < 3) {  // grey (what sgcal writes; an alpha channel is ignored): the values as stored
    img.values.resize(pixels);
    bool read = false;
    if (img.bits == 8) {
      std::vector<std::uint8_t> raw8(pixels);
      read = in->read_image(0, 0, 0, 1, oiio::TypeDesc::UINT8, raw8.data());
      std::copy(raw8.begin(), raw8.end(), img.values.begin());
    } else {
      read = in->read_image(0, 0, 0, 1, oiio::TypeDesc::UINT16, img.values.data());
    }
    if (!read) throw InputError(fmt::format("{}: truncated or corrupt image ({})", path, in->geterror()));
    return img;
  }
  // Colour: BT.601 luma of the first three channels, read at 16 bits (OIIO rescales 8-bit by 257: undone).
  std::vector<std::uint16_t> raw(pixels * 3);
  if (!in->read_image(0, 0, 0, 3, oiio::TypeDesc::UINT16, raw.data()))
    throw InputError(fmt::format("{}: truncated or corrupt image ({})", path, in->geterror()));
  img.values.resize(pixels);
  const double scale = img.bits == 8 ? 1.0 / 257.0 : 1.0;
  for (size_t i = 0; i < pixels; ++i) {
    const double y = 0.299 * raw[3 * i] + 0.587 * raw[3 * i + 1] + 0.114 * raw[3 * i + 2];
    img.values[i] = static_cast<std::uint16_t>(std::lround(y * scale));
  }
  return img;
}

FloatImage ReadFloatExr(const std::string& path) {
  auto in = OpenImage(path);
  const oiio::ImageSpec& spec = in->spec();
  FloatImage img;
  img.width = spec.width;
  img.height = spec.height;
  img.values.resize(static_cast<size_t>(img.width) * static_cast<size_t>(img.height));
  if (!in->read_image(0, 0, 0, 1, oiio::TypeDesc::FLOAT, img.values.data()))
    throw InputError(fmt::format("{}: truncated or corrupt image ({})", path, in->geterror()));
  float K[9], T[16];
  if (!spec.getattribute("sgcal:K", oiio::TypeMatrix33, K) || !spec.getattribute("worldToCamera", oiio::TypeMatrix44, T))
    throw InputError(fmt::format("{}: field 'sgcal:K' / 'worldToCamera': expected in the EXR header, got none", path));
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) img.metadata.K(r, c) = static_cast<double>(K[3 * r + c]);
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c) img.metadata.T_camera_base(c, r) = static_cast<double>(T[4 * r + c]);
  return img;
}

}  // namespace sgcal
