// The dataset manifest and frame JSON: written and read by one owner; the
// frame fields of a rendered truth and of an imported frame read the same.
#include "io/dataset_file.h"

#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>

#include "io/json_file.h"
#include "scenes/errors.h"

namespace sgcal {
namespace {

namespace fs = std::filesystem;

FrameInfo SampleFrame() {
  FrameInfo f;
  f.id = "left_p004_s2";
  f.camera_name = "left";
  f.intrinsics = PinholeIntrinsics::FromFocalLength(6.0, 4.65, 1024, 768);
  f.intrinsics.distortion = {-0.08, 0.01, 1e-4, -2e-4, 0.0};
  f.camera_placement = 1;
  f.pose_index = 4;
  f.shot_index = 2;
  f.encoder_readings_m = {0.011, 0.022, 0.033, 0.044, 0.055, 0.066};
  f.image_bits = 12;
  return f;
}

TEST(DatasetFileTest, FrameInfoRoundTripsForBothKinds) {
  for (const char* format : {"sgcal-truth", "sgcal-frame"}) {
    const FrameInfo a = SampleFrame();
    nlohmann::json j = FrameInfoJson(a, format);
    j["image"] = {{"bits", *a.image_bits}};
    const std::string path = ::testing::TempDir() + "/sgcal_frame.json";
    WriteTextFileAtomic(path, j.dump(2));
    const FrameInfo b = ReadFrameInfo(path);
    EXPECT_EQ(b.id, a.id);
    EXPECT_EQ(b.camera_name, a.camera_name);
    EXPECT_EQ(b.intrinsics.K(), a.intrinsics.K());
    EXPECT_EQ(b.intrinsics.distortion, a.intrinsics.distortion);
    EXPECT_EQ(b.intrinsics.width, 1024);
    EXPECT_EQ(b.camera_placement, 1);
    EXPECT_EQ(b.pose_index, 4);
    EXPECT_EQ(b.shot_index, 2);
    EXPECT_EQ(b.encoder_readings_m, a.encoder_readings_m);
    EXPECT_EQ(b.image_bits, 12);
  }
}

TEST(DatasetFileTest, RequiredFrameFieldsAreRequired) {
  const std::string path = ::testing::TempDir() + "/sgcal_frame_bad.json";
  for (const char* field : {"pose_index", "shot_index", "camera_placement", "encoder_readings", "camera"}) {
    nlohmann::json j = FrameInfoJson(SampleFrame(), "sgcal-frame");
    j.erase(field);
    WriteTextFileAtomic(path, j.dump());
    try {
      ReadFrameInfo(path);
      ADD_FAILURE() << field << " missing was accepted";
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(std::string("field '") + field + "'"), std::string::npos) << e.what();
    }
  }
  nlohmann::json j = FrameInfoJson(SampleFrame(), "sgcal-frame");
  j["pose_index"] = -1;
  WriteTextFileAtomic(path, j.dump());
  EXPECT_THROW(ReadFrameInfo(path), InputError);
}

TEST(DatasetFileTest, ManifestRoundTripsImportedAndRenderedEntries) {
  const fs::path dir = fs::path(::testing::TempDir()) / "sgcal_manifest";
  fs::create_directories(dir);
  DatasetManifest m;
  m.seed = 18446744073709551615ULL;
  m.scene = "scene.yaml";
  DatasetEntry rendered{"a_p000_s0", "images/a/p000_s0.png", "truth/a_p000_s0.json", true, "a", 0, 0, 0, "", "masks/a/p000.png", ""};
  DatasetEntry imported{"b_p001_s0", "images/b/p001_s0.png", "frames/b_p001_s0.json", false, "b", 1, 1, 0, "", "", ""};
  m.frames = {rendered, imported};
  WriteTextFileAtomic((dir / "manifest.json").string(), DatasetManifestJson(m).dump(2));
  const DatasetManifest back = ReadDatasetManifest(dir.string());
  EXPECT_EQ(back.seed, m.seed);
  ASSERT_EQ(back.frames.size(), 2u);
  EXPECT_TRUE(back.frames[0].frame_is_truth);
  EXPECT_EQ(back.frames[0].mask, "masks/a/p000.png");
  EXPECT_FALSE(back.frames[1].frame_is_truth);
  EXPECT_EQ(back.frames[1].frame, "frames/b_p001_s0.json");
  EXPECT_EQ(back.frames[1].camera_placement, 1);
  EXPECT_EQ(back.Path(back.frames[1].image), (dir / "images/b/p001_s0.png").string());
  EXPECT_EQ(DatasetManifestJson(back).dump(), DatasetManifestJson(m).dump());
}

}  // namespace
}  // namespace sgcal
