// Fuzz target: the image loader (io/image_io.h, ReadGrayImage through
// OpenImageIO). The input bytes are written to a file named by their magic
// number, as datasets name their images: "input.tif" for TIFF ("II*\0",
// "MM\0*"), "input.png" otherwise. Bad input must end in InputError or
// RunError; anything else escaping is a finding.
//
// Scope: PNG and TIFF, the formats of sgcal datasets. OpenImageIO would by
// default hand a file its PNG reader rejects to every other reader it has
// (LibRaw, DCMTK, HEIF, ...: 20 times slower here, and code sgcal never
// means to run); the target turns that off ("try_all_readers" = 0, see
// README.md), so a non-PNG input ends in the PNG reader's error.
//
// In the libFuzzer build (SGCAL_LIBFUZZER) a custom mutator rewrites the CRCs
// of PNG chunks after most mutations: libpng rejects a chunk whose CRC does not
// match, so without it nearly every mutation of a header would stop there.
#include <array>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <string>

#include <OpenImageIO/imageio.h>

#include "io/image_io.h"
#include "scenes/errors.h"
#include "tests/fuzz/fuzz_util.h"

namespace {

bool IsTiff(const std::uint8_t* data, std::size_t size) {
  return size >= 4 && (std::memcmp(data, "II*\0", 4) == 0 || std::memcmp(data, "MM\0*", 4) == 0);
}

#ifdef SGCAL_LIBFUZZER
constexpr std::uint8_t kPngMagic[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};

bool IsPng(const std::uint8_t* data, std::size_t size) { return size >= 8 && std::memcmp(data, kPngMagic, 8) == 0; }

std::uint32_t Be32(const std::uint8_t* p) {
  return (std::uint32_t{p[0]} << 24) | (std::uint32_t{p[1]} << 16) | (std::uint32_t{p[2]} << 8) | std::uint32_t{p[3]};
}

std::uint32_t Crc32(const std::uint8_t* p, std::size_t n) {
  static const std::array<std::uint32_t, 256> table = [] {
    std::array<std::uint32_t, 256> t{};
    for (std::uint32_t i = 0; i < 256; ++i) {
      std::uint32_t c = i;
      for (int k = 0; k < 8; ++k) c = (c & 1u) != 0 ? 0xEDB88320u ^ (c >> 1) : c >> 1;
      t[i] = c;
    }
    return t;
  }();
  std::uint32_t c = 0xFFFFFFFFu;
  for (std::size_t i = 0; i < n; ++i) c = table[(c ^ p[i]) & 0xFFu] ^ (c >> 8);
  return c ^ 0xFFFFFFFFu;
}

// Recomputes the CRC of every whole chunk (length, type, data, CRC) of a PNG.
void FixPngCrcs(std::uint8_t* data, std::size_t size) {
  std::size_t pos = 8;
  while (pos + 12 <= size) {
    const std::size_t length = Be32(data + pos);
    if (length > size - pos - 12) break;
    const std::uint32_t crc = Crc32(data + pos + 4, 4 + length);
    std::uint8_t* out = data + pos + 8 + length;
    for (int i = 0; i < 4; ++i) out[i] = static_cast<std::uint8_t>(crc >> (24 - 8 * i));
    pos += 12 + length;
  }
}
#endif

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const bool configured = OIIO::attribute("try_all_readers", 0);
  (void)configured;
  static const sgcal::fuzz::TempDir dir("image");
  static const std::string png = dir.File("input.png"), tif = dir.File("input.tif");
  const std::string& path = IsTiff(data, size) ? tif : png;
  sgcal::fuzz::WriteFileOrDie(path, data, size);
  try {
    const sgcal::GrayImage image = sgcal::ReadGrayImage(path);
    (void)image;
  } catch (const sgcal::InputError&) {
  } catch (const sgcal::RunError&) {
  }
  return 0;
}

#ifdef SGCAL_LIBFUZZER
extern "C" std::size_t LLVMFuzzerMutate(std::uint8_t* data, std::size_t size, std::size_t max_size);

extern "C" std::size_t LLVMFuzzerCustomMutator(std::uint8_t* data, std::size_t size, std::size_t max_size,
                                               unsigned int seed) {
  size = LLVMFuzzerMutate(data, size, max_size);
  // Three mutations in four get valid CRCs; the rest keep libpng's CRC checks fuzzed.
  if (seed % 4 != 0 && IsPng(data, size)) FixPngCrcs(data, size);
  return size;
}
#endif
