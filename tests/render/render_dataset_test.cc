// sgcal render's datasets: determinism, the truth file contract, bad input.
#include "render/dataset.h"

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <unistd.h>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "render/ground_truth.h"
#include "io/image_io.h"
#include "io/dataset_file.h"
#include "scenes/errors.h"
#include "scenes/joint_clearance.h"
#include "scenes/kinematics.h"
#include "scenes/scene_yaml.h"
#include "tests/test_util.h"

namespace sgcal {
namespace {

namespace fs = std::filesystem;

// The default scene at a quarter of the resolution, two poses: quick to render.
Scene SmallScene() {
  Scene s = DefaultScene();
  for (Camera& c : s.cameras) {
    c.intrinsics = PinholeIntrinsics::FromFocalLength(6.0, 4 * 4.65, 256, 192);
  }
  s.pose_plan.count = 2;
  return s;
}

std::string ReadAll(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// Every file of a and b, compared byte for byte; with `ignore_backend`, truth
// files are compared without the one field that names the backend.
void ExpectSameTree(const fs::path& a, const fs::path& b, bool ignore_backend = false) {
  int files = 0;
  for (const auto& e : fs::recursive_directory_iterator(a)) {
    if (!e.is_regular_file()) continue;
    const fs::path rel = fs::relative(e.path(), a);
    ASSERT_TRUE(fs::exists(b / rel)) << rel;
    if (ignore_backend && rel.begin()->string() == "truth") {
      auto ja = nlohmann::json::parse(ReadAll(e.path())), jb = nlohmann::json::parse(ReadAll(b / rel));
      EXPECT_NE(ja["image"]["backend"], jb["image"]["backend"]);
      ja["image"].erase("backend");
      jb["image"].erase("backend");
      EXPECT_EQ(ja, jb) << rel << " differs";
      ++files;
      continue;
    }
    EXPECT_TRUE(ReadAll(e.path()) == ReadAll(b / rel)) << rel << " differs";
    ++files;
  }
  EXPECT_GT(files, 10);
}

class RenderDatasetTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("sgcal_dataset_test_" + std::to_string(::getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path dir_;
};

TEST_F(RenderDatasetTest, SameSeedSameBytesWhateverTheThreadsAndTheBackend) {
  const Scene scene = SmallScene();
  DatasetOptions o;
  o.shots = 2;
  o.render.samples_per_pixel = 4;
  o.exr = true;
  o.render.masks = true;
  o.threads = 1;
  WriteDataset(scene, o, (dir_ / "a").string());
  o.threads = 2;
  WriteDataset(scene, o, (dir_ / "b").string());
  ExpectSameTree(dir_ / "a", dir_ / "b");
  o.render.backend = GlBackend::kEgl;
  WriteDataset(scene, o, (dir_ / "c").string());
  ExpectSameTree(dir_ / "a", dir_ / "c", /*ignore_backend=*/true);
  // Another seed: other poses and noise.
  Scene other = scene;
  other.seed = 2;
  WriteDataset(other, o, (dir_ / "d").string());
  EXPECT_FALSE(ReadAll(dir_ / "a/images/cam1/p000_s0.png") == ReadAll(dir_ / "d/images/cam1/p000_s0.png"));
  // Two shots of one pose: same scene, other noise.
  EXPECT_FALSE(ReadAll(dir_ / "a/images/cam1/p000_s0.png") == ReadAll(dir_ / "a/images/cam1/p000_s1.png"));
}

TEST_F(RenderDatasetTest, ManifestAndTruthFollowTheConventions) {
  const Scene scene = SmallScene();
  DatasetOptions o;
  o.render.shading = Shading::kFlat;
  o.render.samples_per_pixel = 2;
  const DatasetSummary s = WriteDataset(scene, o, (dir_ / "ds").string());
  EXPECT_EQ(s.frames, 6);
  const auto manifest = nlohmann::json::parse(ReadAll(dir_ / "ds/manifest.json"));
  EXPECT_EQ(manifest["format"], "sgcal-dataset");
  EXPECT_EQ(manifest["version"], 1);
  EXPECT_EQ(manifest["seed"], scene.seed);
  EXPECT_EQ(manifest["scene"], "scene.yaml");
  ASSERT_EQ(manifest["frames"].size(), 6u);
  EXPECT_TRUE(fs::exists(dir_ / "ds/scene.yaml"));
  for (const auto& f : manifest["frames"]) {
    ASSERT_TRUE(fs::exists(dir_ / "ds" / f["image"].get<std::string>()));
    const auto t = nlohmann::json::parse(ReadAll(dir_ / "ds" / f["truth"].get<std::string>()));
    for (const char* key : {"format", "version", "id", "camera", "camera_placement", "pose_index", "shot_index",
                            "T_camera_base", "T_base_effector", "encoder_readings", "leg_lengths", "legs"})
      EXPECT_TRUE(t.contains(key)) << key;
    for (const char* key : {"name", "K", "distortion", "width", "height"}) EXPECT_TRUE(t["camera"].contains(key)) << key;
    EXPECT_EQ(t["id"], f["id"]);
    ASSERT_EQ(t["legs"].size(), 6u);
    for (const auto& leg : t["legs"]) {
      for (const char* key : {"index", "radius", "A_camera", "B_camera", "u_camera", "in_view", "lines_px", "h_camera",
                              "segments_px"})
        EXPECT_TRUE(leg.contains(key)) << key;
      // lines_px ~ K^-T h_camera with the same sign, a^2 + b^2 = 1.
      Eigen::Matrix3d K;
      for (int r = 0; r < 3; ++r)
        for (int c = 0; c < 3; ++c) K(r, c) = t["camera"]["K"][r][c];
      for (int i = 0; i < 2; ++i) {
        const Vec3 h(leg["h_camera"][i][0], leg["h_camera"][i][1], leg["h_camera"][i][2]);
        const Vec3 l(leg["lines_px"][i][0], leg["lines_px"][i][1], leg["lines_px"][i][2]);
        EXPECT_NEAR(l.head<2>().norm(), 1.0, 1e-12);
        const Vec3 expected = K.inverse().transpose() * h;
        EXPECT_NEAR((expected / expected.head<2>().norm() - l).norm(), 0.0, 1e-9);
      }
    }
    // The truth is the scene's geometry: leg lengths from inverse kinematics of T_base_effector.
    Iso3 T = Iso3::Identity();
    for (int r = 0; r < 4; ++r)
      for (int c = 0; c < 4; ++c) T.matrix()(r, c) = t["T_base_effector"][r][c];
    const LegState legs = InverseKinematics(scene.platform, T);
    for (size_t j = 0; j < 6; ++j) EXPECT_NEAR(t["leg_lengths"][j].get<double>(), legs.length_m[j], 1e-12);
  }
  // The saved scene rebuilds the dataset bit for bit.
  WriteDataset(LoadSceneFile((dir_ / "ds/scene.yaml").string()), o, (dir_ / "again").string());
  ExpectSameTree(dir_ / "ds", dir_ / "again");
}

// With joint clearance every frame's truth holds the displaced joint centres of its pose (the same for
// every placement and shot), leg lengths and readings follow them, and the images change with them.
TEST_F(RenderDatasetTest, JointClearanceMovesTheTruthTheReadingsAndTheImages) {
  const Scene scene = SmallScene();
  DatasetOptions o;
  o.render.shading = Shading::kFlat;
  o.shots = 2;
  WriteDataset(scene, o, (dir_ / "none").string());
  const double c = 0.5e-3;
  o.joint_clearance_m = c;
  WriteDataset(scene, o, (dir_ / "loose").string());
  const auto manifest = nlohmann::json::parse(ReadAll(dir_ / "loose/manifest.json"));
  EXPECT_EQ(manifest["joint_clearance_m"].get<double>(), c);
  EXPECT_FALSE(nlohmann::json::parse(ReadAll(dir_ / "none/manifest.json")).contains("joint_clearance_m"));
  EXPECT_EQ(ReadDatasetManifest((dir_ / "loose").string()).joint_clearance_m, c);
  int frames = 0;
  double largest_move_m = 0.0;
  for (const auto& f : manifest["frames"]) {
    const auto t = nlohmann::json::parse(ReadAll(dir_ / "loose" / f["truth"].get<std::string>()));
    const auto t0 = nlohmann::json::parse(ReadAll(dir_ / "none" / f["truth"].get<std::string>()));
    Iso3 T = Iso3::Identity(), T_cb = Iso3::Identity();
    for (int r = 0; r < 4; ++r)
      for (int col = 0; col < 4; ++col) {
        T.matrix()(r, col) = t["T_base_effector"][r][col];
        T_cb.matrix()(r, col) = t["T_camera_base"][r][col];
      }
    EXPECT_EQ(t["T_base_effector"], t0["T_base_effector"]);  // the commanded pose is the same
    const JointOffsets off = DatasetJointOffsets(scene.seed, t["pose_index"].get<int>(), c);
    for (int j = 0; j < 6; ++j) {
      const size_t J = static_cast<size_t>(j);
      const Vec3 A = scene.platform.A_in_base(j) + off[J], B = T * scene.platform.B_in_effector(j) + off[6 + J];
      const auto& leg = t["legs"][J];
      const Vec3 A_camera(leg["A_camera"][0], leg["A_camera"][1], leg["A_camera"][2]);
      const Vec3 B_camera(leg["B_camera"][0], leg["B_camera"][1], leg["B_camera"][2]);
      EXPECT_NEAR((A_camera - T_cb * A).norm(), 0.0, 1e-12);
      EXPECT_NEAR((B_camera - T_cb * B).norm(), 0.0, 1e-12);
      EXPECT_NEAR(t["leg_lengths"][J].get<double>(), (B - A).norm(), 1e-12);
      EXPECT_NEAR(t["encoder_readings"][J].get<double>(), (B - A).norm() - scene.platform.q0_m(j), 1e-12);
      const Vec3 A0(t0["legs"][J]["A_camera"][0], t0["legs"][J]["A_camera"][1], t0["legs"][J]["A_camera"][2]);
      EXPECT_LE((A_camera - A0).norm(), c * (1.0 + 1e-9));
      largest_move_m = std::max(largest_move_m, (A_camera - A0).norm());
    }
    EXPECT_FALSE(ReadAll(dir_ / "loose" / f["image"].get<std::string>()) ==
                 ReadAll(dir_ / "none" / f["image"].get<std::string>()))
        << f["image"];
    ++frames;
  }
  EXPECT_EQ(frames, 12);
  EXPECT_GT(largest_move_m, 0.5 * c);
  // Same seed, same bytes.
  WriteDataset(scene, o, (dir_ / "again").string());
  ExpectSameTree(dir_ / "loose", dir_ / "again");
  o.joint_clearance_m = 0.02;
  EXPECT_THROW(WriteDataset(scene, o, (dir_ / "too_loose").string()), InputError);
  EXPECT_FALSE(fs::exists(dir_ / "too_loose"));
}

TEST_F(RenderDatasetTest, TiffExrDepthAndMasksCarryWhatTheySay) {
  const Scene scene = SmallScene();
  DatasetOptions o;
  o.render.samples_per_pixel = 4;
  o.image_format = "tiff";
  o.exr = true;
  o.render.depth = true;
  o.render.masks = true;
  WriteDataset(scene, o, (dir_ / "ds").string());
  const auto manifest = nlohmann::json::parse(ReadAll(dir_ / "ds/manifest.json"));
  const auto& f = manifest["frames"][0];
  const GrayImage tif = ReadGrayImage((dir_ / "ds" / f["image"].get<std::string>()).string());
  EXPECT_EQ(tif.width, 256);
  EXPECT_EQ(tif.bits, 8);
  // EXR headers: K and the camera pose.
  const FloatImage exr = ReadFloatExr((dir_ / "ds" / f["exr"].get<std::string>()).string());
  const FloatImage depth = ReadFloatExr((dir_ / "ds" / f["depth"].get<std::string>()).string());
  const Camera& cam = scene.cameras[0];
  EXPECT_NEAR((exr.metadata.K - cam.intrinsics.K()).norm(), 0.0, 1e-4);
  EXPECT_NEAR((exr.metadata.T_camera_base - cam.T_camera_base().matrix()).norm(), 0.0, 1e-6);
  // Depth is camera z: at a leg's axis point it is that point's z minus at most R.
  const GrayImage mask = ReadGrayImage((dir_ / "ds" / f["mask"].get<std::string>()).string());
  const auto t = nlohmann::json::parse(ReadAll(dir_ / "ds" / f["truth"].get<std::string>()));
  int checked = 0;
  for (const auto& leg : t["legs"]) {
    const Vec3 A(leg["A_camera"][0], leg["A_camera"][1], leg["A_camera"][2]);
    const Vec3 u(leg["u_camera"][0], leg["u_camera"][1], leg["u_camera"][2]);
    const Vec3 M = A + 0.12 * u;
    const Vec2 px = cam.intrinsics.Project(M);
    const size_t i = static_cast<size_t>(std::lround(px.y())) * 256 + static_cast<size_t>(std::lround(px.x()));
    if (mask.values[i] != leg["index"].get<int>()) continue;  // hidden by a leg in front
    EXPECT_LE(depth.values[i], M.z() + 1e-4);
    EXPECT_GE(depth.values[i], M.z() - scene.platform.leg().radius_m - 2e-3);
    ++checked;
  }
  EXPECT_GE(checked, 3);
}

TEST_F(RenderDatasetTest, BadOutputFoldersAreRefusedAndNothingIsHalfWritten) {
  const Scene scene = SmallScene();
  DatasetOptions o;
  o.render.shading = Shading::kFlat;
  o.render.samples_per_pixel = 1;
  // A non-empty folder that is not a dataset is not replaced.
  fs::create_directories(dir_ / "precious");
  std::ofstream(dir_ / "precious" / "notes.txt") << "keep me";
  EXPECT_THROW(WriteDataset(scene, o, (dir_ / "precious").string()), InputError);
  EXPECT_EQ(ReadAll(dir_ / "precious" / "notes.txt"), "keep me");
  // A file where the folder should be; a missing parent.
  std::ofstream(dir_ / "file") << "x";
  EXPECT_THROW(WriteDataset(scene, o, (dir_ / "file").string()), InputError);
  EXPECT_THROW(WriteDataset(scene, o, (dir_ / "no/such/parent/out").string()), InputError);
  // A run that fails part-way (here: its pose plan cannot be sampled) leaves no trace.
  Scene impossible = scene;
  impossible.pose_plan.workspace.min_rcond = 0.99;
  impossible.pose_plan.max_attempts_per_pose = 5;
  EXPECT_THROW(WriteDataset(impossible, o, (dir_ / "out").string()), RunError);
  EXPECT_FALSE(fs::exists(dir_ / "out"));
  for (const auto& e : fs::directory_iterator(dir_))
    EXPECT_EQ(e.path().filename().string().find("sgcal-staging"), std::string::npos) << e.path();
  // Re-rendering over an existing dataset replaces it whole.
  WriteDataset(scene, o, (dir_ / "out").string());
  EXPECT_TRUE(fs::exists(dir_ / "out" / "manifest.json"));
  WriteDataset(scene, o, (dir_ / "out").string());
  EXPECT_TRUE(fs::exists(dir_ / "out" / "manifest.json"));
}

TEST(RenderBackendTest, MissingBackendLibraryIsAClearError) {
  ::setenv("SGCAL_OSMESA_LIBRARY", "libsgcal-no-such-osmesa.so", 1);
  try {
    Renderer r(RenderOptions{});
    FAIL() << "expected a RunError";
  } catch (const RunError& e) {
    EXPECT_NE(std::string(e.what()).find("render backend 'osmesa' is not available"), std::string::npos) << e.what();
  }
  ::unsetenv("SGCAL_OSMESA_LIBRARY");
  EXPECT_THROW(ParseGlBackend("vulkan"), InputError);
}

TEST(RenderBackendTest, ResolutionBeyondTheBackendIsAnInputError) {
  Scene scene = DefaultScene();
  RenderOptions o;
  o.shading = Shading::kFlat;
  o.samples_per_pixel = 1;
  Renderer r(o);
  PinholeIntrinsics huge = scene.cameras[0].intrinsics;
  huge.width = r.context().max_framebuffer_size() + 1;
  EXPECT_THROW(r.Render(scene, scene.cameras[0], huge, scene.platform.T_base_effector_home()), InputError);
}

TEST(GroundTruthTest, LegLeavingTheImageIsNotInView) {
  Scene scene = DefaultScene();
  // Aim camera 1 far to the side: its legs leave the image.
  Camera& cam = scene.cameras[0];
  cam.T_base_camera = *LookAt(Vec3(0.75, 0.0, 0.2), Vec3(0.0, 0.35, 0.15), Vec3::UnitZ());
  const Iso3& home = scene.platform.T_base_effector_home();
  const FrameTruth t = ComputeFrameTruth(scene, 0, 0, 0, home, InverseKinematics(scene.platform, home).encoder_m);
  int out = 0;
  for (const LegTruth& l : t.legs) out += !l.in_view && l.status == "out_of_view";
  EXPECT_GE(out, 1);
  // The default placements see their observed legs.
  const Scene standard = DefaultScene();
  const FrameTruth d = ComputeFrameTruth(standard, 0, 0, 0, home, InverseKinematics(scene.platform, home).encoder_m);
  for (int leg : standard.cameras[0].observed_legs) EXPECT_TRUE(d.legs[static_cast<size_t>(leg - 1)].in_view);
}

}  // namespace
}  // namespace sgcal
