// Images in and out: grey levels kept exactly, colour read as BT.601 luma, and
// files whose headers promise what they cannot hold refused before decoding.
#include "io/image_io.h"

#include <unistd.h>

#include <filesystem>
#include <cstdio>
#include <fstream>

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
