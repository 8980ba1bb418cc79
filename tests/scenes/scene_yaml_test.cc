#include "scenes/scene_yaml.h"

#include "scenes/default_scene.h"

#include <cctype>
#include <fstream>
#include <sstream>

#include <gtest/gtest.h>

#include "scenes/errors.h"
#include "scenes/identification.h"
#include "tests/test_util.h"

namespace sgcal {
namespace {

std::string ReadFile(const std::string& path) {
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

void ExpectScenesEqual(const Scene& a, const Scene& b, double tol) {
  EXPECT_EQ(a.name, b.name);
  EXPECT_EQ(a.seed, b.seed);
  const auto pa = ParametersFromPlatform(a.platform), pb = ParametersFromPlatform(b.platform);
  for (int i = 0; i < kNumParameters; ++i) EXPECT_NEAR(pa[i], pb[i], tol) << ParameterNames()[static_cast<size_t>(i)];
  for (int j = 0; j < 6; ++j) {
    EXPECT_NEAR((a.platform.A_in_base(j) - b.platform.A_in_base(j)).norm(), 0.0, tol);
    EXPECT_NEAR((a.platform.B_in_effector(j) - b.platform.B_in_effector(j)).norm(), 0.0, tol);
  }
  EXPECT_NEAR((a.platform.T_base_effector_home().matrix() - b.platform.T_base_effector_home().matrix()).norm(), 0, tol);
  EXPECT_EQ(a.platform.q_min_m(), b.platform.q_min_m());
  EXPECT_EQ(a.platform.q_max_m(), b.platform.q_max_m());
  ASSERT_EQ(a.cameras.size(), b.cameras.size());
  for (size_t c = 0; c < a.cameras.size(); ++c) {
    EXPECT_EQ(a.cameras[c].name, b.cameras[c].name);
    EXPECT_NEAR((a.cameras[c].intrinsics.K() - b.cameras[c].intrinsics.K()).norm(), 0.0, 1e-9);
    EXPECT_NEAR((a.cameras[c].T_base_camera.matrix() - b.cameras[c].T_base_camera.matrix()).norm(), 0.0, tol);
    EXPECT_EQ(a.cameras[c].observed_legs, b.cameras[c].observed_legs);
  }
  EXPECT_EQ(a.lights.size(), b.lights.size());
  EXPECT_EQ(a.materials.size(), b.materials.size());
  EXPECT_EQ(a.pose_plan.kind, b.pose_plan.kind);
  EXPECT_EQ(a.pose_plan.count, b.pose_plan.count);
  const auto qa = ResolvePosePlan(a.platform, a.pose_plan, a.seed), qb = ResolvePosePlan(b.platform, b.pose_plan, b.seed);
  ASSERT_EQ(qa.size(), qb.size());
  for (size_t k = 0; k < qa.size(); ++k) EXPECT_NEAR((qa[k].matrix() - qb[k].matrix()).norm(), 0.0, 1e3 * tol);
}

TEST(SceneYamlTest, DefaultSceneRoundTripsThroughYaml) {
  const Scene scene = DefaultScene();
  const std::string yaml = SceneToYaml(scene);
  const Scene back = ParseSceneYaml(yaml, "roundtrip.yaml");
  ExpectScenesEqual(scene, back, 1e-15);
  EXPECT_EQ(SceneToYaml(back), yaml);  // and prints the same bytes again
}

TEST(SceneYamlTest, ExampleFileIsTheBuiltInDefaultScene) {
  const Scene file = LoadSceneFile(testing::SourcePath("examples/deltalab.yaml"));
  ExpectScenesEqual(DefaultScene(), file, 1e-12);
}

TEST(SceneYamlTest, ExplicitExampleResolvesItsFourPoses) {
  const Scene s = LoadSceneFile(testing::SourcePath("examples/explicit-poses.yaml"));
  const auto poses = ResolvePosePlan(s.platform, s.pose_plan, s.seed);
  ASSERT_EQ(poses.size(), 4u);
  EXPECT_NEAR(poses[0].translation().z(), 0.31, 1e-15);
  EXPECT_NEAR(RpyFromRotation(poses[0].linear()).z(), 5 * M_PI / 180, 1e-15);
  // The fourth is given by encoder readings: forward kinematics must reproduce them.
  const auto q = InverseKinematics(s.platform, poses[3]).encoder_m;
  EXPECT_NEAR(q[0], 0.06, 1e-12);
  EXPECT_NEAR(q[1], 0.05, 1e-12);
}

// Each malformed scene is refused with the file, the field and what was expected.
struct BadCase {
  const char* what;
  const char* from;     // text in examples/explicit-poses.yaml ...
  const char* to;       // ... replaced by this
  const char* message;  // must appear in the error
};

class BadSceneTest : public ::testing::TestWithParam<BadCase> {};

TEST_P(BadSceneTest, IsRefusedWithFileAndField) {
  const BadCase& c = GetParam();
  std::string text = ReadFile(testing::SourcePath("examples/explicit-poses.yaml"));
  const size_t at = text.find(c.from);
  ASSERT_NE(at, std::string::npos) << c.from;
  text.replace(at, std::string(c.from).size(), c.to);
  try {
    ParseSceneYaml(text, "bad.yaml");
    FAIL() << c.what << ": accepted";
  } catch (const InputError& e) {
    const std::string m = e.what();
    EXPECT_EQ(m.rfind("bad.yaml", 0), 0u) << m;
    EXPECT_NE(m.find(c.message), std::string::npos) << c.what << ": " << m;
  }
}

INSTANTIATE_TEST_SUITE_P(
    Cases, BadSceneTest,
    ::testing::Values(
        BadCase{"missing field", "  stroke_m: [0.0, 0.100]\n", "", "field 'platform.stroke_m': expected a list of 2 numbers, got nothing"},
        BadCase{"wrong type", "stroke_m: [0.0, 0.100]", "stroke_m: [0.0, abc]", "field 'platform.stroke_m[1]' (line 10): expected a number, got 'abc'"},
        BadCase{"five legs", "encoder_offsets_m: [0.27, 0.27, 0.27, 0.27, 0.27, 0.27]",
                "encoder_offsets_m: [0.27, 0.27, 0.27, 0.27, 0.27]", "'platform.encoder_offsets_m' (line 9): expected a list of 6 numbers, got a list of 5 items"},
        BadCase{"five joints", "angles_deg: [-15, 15, 105, 135, 225, 255]", "angles_deg: [-15, 15, 105, 135, 225]",
                "platform.base_joints_m.angles_deg' (line 7): expected a list of 6 numbers"},
        BadCase{"five joints as a list", "base_joints_m: {radius_m: 0.200, angles_deg: [-15, 15, 105, 135, 225, 255]}",
                "base_joints_m: [[0.2, 0, 0], [0, 0.2, 0], [-0.2, 0, 0], [0, -0.2, 0], [0.1, 0.1, 0]]",
                "'platform.base_joints_m' (line 7): expected a list of 6 items, got a list of 5 items"},
        BadCase{"negative radius", "leg: {radius_m: 0.010", "leg: {radius_m: -0.010",
                "'platform.leg.radius_m' (line 11): expected a positive radius, got -0.01"},
        BadCase{"q_min >= q_max", "stroke_m: [0.0, 0.100]", "stroke_m: [0.1, 0.05]",
                "'platform.stroke_m' (line 10): expected [q_min, q_max] with q_min < q_max, got [0.1, 0.05]"},
        BadCase{"camera looking away", "target_m: [0, 0, 0.15]", "target_m: [1.5, 0, 0.15]",
                "'cameras[0].placement' (line 16): expected a camera that looks at the platform"},
        BadCase{"leg out of the image", "fx: 1290.3, fy: 1290.3", "fx: 9000, fy: 9000",
                "'cameras[0].placement' (line 16): expected observed leg 1 inside the 1024x768 image"},
        BadCase{"pose outside the stroke", "position_m: [0, 0, 0.31]", "position_m: [0, 0, 0.45]",
                "field 'poses.list[0]': expected a pose inside the workspace, got leg 1: encoder reading"},
        BadCase{"readings outside the stroke", "encoder_m: [0.06, 0.05, 0.06, 0.05, 0.06, 0.05]",
                "encoder_m: [0.06, 0.05, 0.06, 0.05, 0.06, 0.15]", "field 'poses.list[3]': expected encoder readings with a forward kinematics solution"},
        BadCase{"home outside the stroke", "home_pose: {position_m: [0, 0, 0.300]", "home_pose: {position_m: [0, 0, 0.2]",
                "'platform.home_pose' (line 12): expected a pose inside the stroke and joint limits, got leg 1: encoder reading"},
        BadCase{"unknown key", "  stroke_m:", "  strok_m: [0, 1]\n  stroke_m:", "field 'platform.strok_m' (line 10): expected one of the keys"},
        BadCase{"bad observed leg", "observed_legs: [1, 2, 3, 6]", "observed_legs: [1, 2, 3, 7]",
                "'cameras[0].observed_legs' (line 17): expected leg indices in 1..6, got 7"},
        BadCase{"wrong format", "format: sgcal-scene", "format: something-else", "field 'format' (line 3): expected 'sgcal-scene'"},
        BadCase{"wrong version", "version: 1", "version: 7", "field 'version' (line 4): expected 1, got '7'"},
        BadCase{"YAML syntax", "  plan: explicit", "  plan: [explicit", "bad.yaml:20:7: not valid YAML"},
        BadCase{"unknown plan", "plan: explicit", "plan: spiral", "field 'poses.plan' (line 19): expected one of extreme_leg_lengths"},
        BadCase{"non-finite", "radius_m: 0.120", "radius_m: .nan", "'platform.effector_joints_m.radius_m' (line 8): expected a finite number"},
        BadCase{"collinear joints", "base_joints_m: {radius_m: 0.200, angles_deg: [-15, 15, 105, 135, 225, 255]}",
                "base_joints_m: [[0.2, 0, 0], [0.1, 0.15, 0], [0, 0, 0], [-0.1, 0.15, 0], [-0.2, 0, 0], [0, -0.2, 0]]",
                "field 'platform.base_joints_m' (line 7): expected joints 1, 3, 5 not collinear"},
        BadCase{"duplicate joint", "effector_joints_m: {radius_m: 0.120, angles_deg: [-45, 45, 75, 165, 195, 285]}",
                "effector_joints_m: {radius_m: 0.120, angles_deg: [-45, 45, 75, 165, 195, 45]}",
                "field 'platform.effector_joints_m[5]': expected a joint distinct from joint 2"},
        BadCase{"section longer than the leg", "observed_section_m: [0.030, 0.220]", "observed_section_m: [0.030, 0.290]",
                "field 'platform.leg.observed_section_m' (line 11): expected an end below the shortest leg length"},
        BadCase{"degenerate look-at", "target_m: [0, 0, 0.15]", "target_m: [0.75, 0.0, 0.20]",
                "field 'cameras[0].placement.look_at' (line 16): expected an eye distinct from the target"}),
    [](const ::testing::TestParamInfo<BadCase>& param_info) {
      std::string name;
      for (const char* c = param_info.param.what; *c; ++c) name += std::isalnum(static_cast<unsigned char>(*c)) ? *c : '_';
      return name;
    });

TEST(SceneYamlTest, DefaultSceneIsThePapersSetUp) {
  const Scene s = DefaultScene();
  EXPECT_EQ(FirstSceneProblem(s), std::nullopt);
  EXPECT_EQ(ValidateScene(s), "");
  ASSERT_EQ(s.cameras.size(), 3u);  // L = 3 placements (section 4.1)
  int equations = 0;
  std::array<int, 6> seen{};
  for (const Camera& c : s.cameras) {
    ASSERT_EQ(c.observed_legs.size(), 4u);  // m_alpha = 4
    equations += 4 * 3 / 2;
    for (int leg : c.observed_legs) ++seen[static_cast<size_t>(leg - 1)];
    EXPECT_EQ(c.intrinsics.width, 1024);
    EXPECT_EQ(c.intrinsics.height, 768);
    EXPECT_NEAR(c.intrinsics.fx, 6e-3 / 4.65e-6, 1e-9);  // 6 mm lens
  }
  EXPECT_GE(equations, 12);  // eq. 8
  for (int n : seen) EXPECT_GE(n, 1);  // every leg observed at least once
  EXPECT_EQ(s.pose_plan.kind, PosePlan::Kind::kExtremeLegLengths);
  EXPECT_EQ(s.pose_plan.count, 15);
}

TEST(SceneYamlTest, NoCamerasIsRefused) {
  std::string text = ReadFile(testing::SourcePath("examples/explicit-poses.yaml"));
  const size_t from = text.find("cameras:\n"), to = text.find("poses:\n");
  text.replace(from, to - from, "cameras: []\n");
  try {
    ParseSceneYaml(text, "bad.yaml");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("bad.yaml: field 'cameras' (line 13): expected at least one camera, got none"),
              std::string::npos)
        << e.what();
  }
}

// Without a `lights` key a scene gets deltalab's lights scaled to its
// platform; `lights: []` is no light at all (render and run then refuse it).
TEST(SceneYamlTest, NoLightsKeyGivesDefaultLightsScaledToThePlatform) {
  std::string text = ReadFile(testing::SourcePath("examples/deltalab.yaml"));
  const size_t from = text.find("\nlights:"), to = text.find("\nmaterials:");
  ASSERT_NE(from, std::string::npos);
  ASSERT_NE(to, std::string::npos);
  std::string scaled = text.substr(0, from) + text.substr(to);
  const size_t r = scaled.find("radius_m: 0.200");
  ASSERT_NE(r, std::string::npos);
  scaled.replace(r, 15, "radius_m: 0.300");  // base joints on a 0.3 m circle: scale 1.5
  const Scene s = ParseSceneYaml(scaled, "nolights.yaml");
  const std::vector<Light> expected = DefaultLights(1.5);
  ASSERT_EQ(s.lights.size(), expected.size());
  for (size_t i = 0; i < expected.size(); ++i) {
    EXPECT_NEAR((s.lights[i].position_in_base - expected[i].position_in_base).norm(), 0.0, 1e-12) << i;
    EXPECT_NEAR(s.lights[i].intensity, expected[i].intensity, 1e-12) << i;
  }
  const Scene none = ParseSceneYaml(text.substr(0, from) + "\nlights: []" + text.substr(to), "none.yaml");
  EXPECT_TRUE(none.lights.empty());
}

TEST(SceneYamlTest, MissingFileIsAnInputError) {
  try {
    LoadSceneFile("/no/such/scene.yaml");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("/no/such/scene.yaml: cannot open"), std::string::npos);
  }
}

}  // namespace
}  // namespace sgcal
