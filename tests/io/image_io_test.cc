// Images in and out: grey levels kept exactly, colour read as BT.601 luma, and
// files whose headers promise what they cannot hold refused before decoding.
#include "io/image_io.h"

#include <unistd.h>

#include <filesystem>
#include <cstdio>
#include <algorithm>
#include <cmath>
#include <fstream>
#include <iterator>

#include <gtest/gtest.h>

#include "scenes/errors.h"
#include "scenes/random.h"
#include "tests/test_util.h"

namespace sgcal {
namespace {

namespace fs = std::filesystem;

class ImageIoTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("sgcal_image_io_test_" + std::to_string(::getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string Path(const std::string& name) const { return (dir_ / name).string(); }
  fs::path dir_;
};

// Seeded random grey images, 8-bit PNG and 16-bit TIFF: every value comes back.
TEST_F(ImageIoTest, GreyLevelsRoundTripExactly) {
  Rng rng(7, 1);
  for (const auto& [name, bits] : {std::pair<std::string, int>{"a.png", 8}, {"b.tif", 16}, {"c.png", 12}}) {
    const int w = 37, h = 23;
    std::vector<std::uint16_t> values(w * h);
    const double top = (1 << bits) - 1;
    for (auto& v : values) v = static_cast<std::uint16_t>(rng.Uniform(0.0, top + 0.999));
    WriteGrayImage(Path(name), w, h, values, bits, {});
    const GrayImage img = ReadGrayImage(Path(name));
    EXPECT_EQ(img.width, w);
    EXPECT_EQ(img.height, h);
    EXPECT_EQ(img.bits, bits <= 8 ? 8 : 16) << name;
    EXPECT_EQ(img.values, values) << name;
  }
}

// Grey PNGs are written by libpng itself (Huffman-only coding): full-range
// 16-bit samples in PNG's byte order, the frame id as the Description text,
// a noisy frame smaller than level-1 deflate made it (371 kB at 1024x768), and
// a folder that is not there named in the error with nothing left behind.
TEST_F(ImageIoTest, GreyPngsKeepSamplesAndDescription) {
  Rng rng(11, 2);
  const int w = 64, h = 48;
  std::vector<std::uint16_t> values(w * h);
  for (auto& v : values) v = static_cast<std::uint16_t>(rng.Uniform(0.0, 65535.999));
  ImageMetadata meta;
  meta.description = "cam1_p004_s2";
  WriteGrayImage(Path("d.png"), w, h, values, 16, meta);
  const GrayImage img = ReadGrayImage(Path("d.png"));
  EXPECT_EQ(img.bits, 16);
  EXPECT_EQ(img.values, values);
  std::ifstream in(Path("d.png"), std::ios::binary);
  const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_NE(bytes.find(std::string("tEXtDescription") + '\0' + "cam1_p004_s2"), std::string::npos);
  EXPECT_NE(bytes.find(std::string("tEXtSoftware") + '\0' + "sgcal"), std::string::npos);
  // A 1024x768 frame of sensor-like noise (sigma 2 DN around 120): Huffman coding of the Sub-filtered
  // rows holds it in well under the 8 bits per pixel of the raw samples.
  const int W = 1024, H = 768;
  std::vector<std::uint16_t> noisy(static_cast<size_t>(W) * H);
  for (auto& v : noisy) v = static_cast<std::uint16_t>(std::lround(std::clamp(120.0 + 2.0 * rng.Normal(), 0.0, 255.0)));
  WriteGrayImage(Path("n.png"), W, H, noisy, 8, meta);
  EXPECT_LT(fs::file_size(Path("n.png")), static_cast<std::uintmax_t>(W) * H / 2);
  EXPECT_EQ(ReadGrayImage(Path("n.png")).values, noisy);
  try {
    WriteGrayImage(Path("no-such-folder/e.png"), w, h, values, 16, meta);
    FAIL() << "expected a RunError";
  } catch (const RunError& e) {
    EXPECT_NE(std::string(e.what()).find("no-such-folder/e.png: cannot write the image"), std::string::npos) << e.what();
  }
  EXPECT_FALSE(fs::exists(dir_ / "no-such-folder"));
}

// A colour PNG reads as 0.299 R + 0.587 G + 0.114 B, rounded (the value
// cv::COLOR_RGB2GRAY gives).
TEST_F(ImageIoTest, ColourReadsAsBt601Luma) {
  const std::uint8_t rgb[] = {255, 0, 0, 0, 255, 0, 0, 0, 255, 10, 200, 90};
  WriteRgbImage(Path("rgb.png"), 4, 1, rgb);
  const GrayImage img = ReadGrayImage(Path("rgb.png"));
  ASSERT_EQ(img.values.size(), 4u);
  EXPECT_EQ(img.values[0], 76);   // 76.245
  EXPECT_EQ(img.values[1], 150);  // 149.685
  EXPECT_EQ(img.values[2], 29);   // 29.07
  EXPECT_EQ(img.values[3], 131);  // 2.99 + 117.4 + 10.26 = 130.65
}

// The fuzz findings (tests/fuzz/crashes/image): a PNG chunk declaring 2 GiB,
// and a 196-byte TIFF whose header declares 123 Mpx. Both are refused naming
// the file, before any pixel is decoded.
TEST_F(ImageIoTest, HeadersPromisingMoreThanTheFileHoldsAreRefused) {
  for (const std::string name : {"png_chunk_length_2gb_alloc.png", "tiff_strips_past_eof_read_as_black_123mpx.tif"}) {
    const std::string path = testing::SourcePath("tests/fuzz/crashes/image/" + name);
    try {
      ReadGrayImage(path);
      FAIL() << "expected an InputError for " << name;
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(path), std::string::npos) << e.what();
    }
  }
  try {
    ReadGrayImage(testing::SourcePath("tests/fuzz/crashes/image/tiff_strips_past_eof_read_as_black_123mpx.tif"));
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("11007x11163 px in a file of 196 bytes"), std::string::npos) << e.what();
  }
  // The image that compresses best, uniform (2048 x 2048), stays well inside
  // the bound on pixels per byte, and is read.
  WriteGrayImage(Path("flat.png"), 2048, 2048, std::vector<std::uint16_t>(2048 * 2048, 17), 8, {});
  const double px_per_byte = 2048.0 * 2048.0 / static_cast<double>(fs::file_size(Path("flat.png")));
  std::printf("uniform 2048x2048 PNG: %.0f px per byte\n", px_per_byte);
  EXPECT_LT(px_per_byte, kMaxImagePixelsPerFileByte / 2.0);
  EXPECT_EQ(ReadGrayImage(Path("flat.png")).values[12345], 17);
}

TEST_F(ImageIoTest, MissingAndNonRegularFilesAreNamed) {
  EXPECT_THROW(ReadGrayImage(Path("none.png")), InputError);
  EXPECT_THROW(ReadGrayImage(dir_.string()), InputError);
  std::ofstream(Path("junk.png")) << "not an image";
  EXPECT_THROW(ReadGrayImage(Path("junk.png")), InputError);
}

}  // namespace
}  // namespace sgcal
