#include "scenes/dataset_spec.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <string>

#include <gtest/gtest.h>

#include "scenes/default_scene.h"
#include "scenes/errors.h"
#include "scenes/kinematics.h"
#include "scenes/pose_plan.h"
#include "scenes/scene_yaml.h"

namespace sgcal {
namespace {

std::string ErrorOf(const std::string& yaml) {
  try {
    ParseDatasetSpec(yaml, "spec.yaml");
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

TEST(DatasetSpec, DocumentedDefaultIsTheDefault) {
  // The printed default spec parses back to exactly the defaults: the documentation cannot drift.
  EXPECT_EQ(DatasetSpecToYaml(ParseDatasetSpec(DefaultDatasetSpecYaml(), "default.yaml")),
            DatasetSpecToYaml(DatasetSpec{}));
  EXPECT_EQ(DatasetSpecToYaml(ParseDatasetSpec("", "empty.yaml")), DatasetSpecToYaml(DatasetSpec{}));
}

TEST(DatasetSpec, ResolvedYamlRoundTripsExactly) {
  DatasetSpec s = ParseDatasetSpec(
      "platform: {size_m: [0.2, 0.3], source: random}\n"
      "cameras: {focal_length_mm: [6.1, 6.1000000000000005], width: 320, height: 240}\n"
      "sensor: {bits: [8, 12], gamma: [1.0, 2.2]}\n"
      "background: {textures: [none, checker]}\n"
      "split: {train: 0.7, val: 0.2, test: 0.1}\n",
      "s.yaml");
  EXPECT_EQ(s.scene.width, 320);
  EXPECT_EQ(s.bits.size(), 2u);
  EXPECT_EQ(s.scene.focal_length_mm.max, 6.1000000000000005);
  const DatasetSpec again = ParseDatasetSpec(DatasetSpecToYaml(s), "again.yaml");
  EXPECT_EQ(DatasetSpecToYaml(again), DatasetSpecToYaml(s));
  EXPECT_EQ(again.scene.focal_length_mm.max, 6.1000000000000005);
}

TEST(DatasetSpec, BadSpecsNameFileFieldAndLine) {
  struct Case {
    const char* yaml;
    const char* expect;
  } cases[] = {
      {"platform: {sise_m: [0.1, 1]}\n", "field 'platform.sise_m'"},
      {"lighting:\n  intensity: 2\n", "field 'lighting.intensity' (line 2)"},
      {"platform: {size_m: [1.0, 0.5]}\n", "min <= max"},
      {"platform: {leg_radius_fraction: [-0.01, 0.05]}\n", "field 'platform.leg_radius_fraction[0]'"},
      {"cameras: {distortion_probability: 1.5}\n", "a number in [0, 1]"},
      {"lighting: {drop_probability: -0.1}\n", "lighting.drop_probability"},
      {"cameras: {width: wide}\n", "field 'cameras.width'"},
      {"sensor: {bits: [8, 9]}\n", "8, 10, 12 or 16"},
      {"materials: {leg_textures: [marble]}\n", "one of none, brushed, checker, noise"},
      {"materials: {leg_textures: []}\n", "at least one"},
      {"render: {shading: toon}\n", "one of photoreal, flat"},
      {"split: {train: 0.5, val: 0.1, test: 0.1}\n", "train + val + test = 1"},
      {"cameras: {count: [4, 2]}\n", "min <= max"},
      {"poses: {rotation_half_range_rad: [0.1, 0.1]}\n", "a list of 3 numbers"},
      {"- just\n- a list\n", "a map"},
  };
  for (const Case& c : cases) {
    const std::string e = ErrorOf(c.yaml);
    EXPECT_NE(e.find("spec.yaml"), std::string::npos) << c.yaml << " -> " << e;
    EXPECT_NE(e.find(c.expect), std::string::npos) << c.yaml << " -> " << e;
  }
}

TEST(DatasetSpec, FrameDependsOnlyOnSeedAndIndex) {
  const DatasetSpec spec;
  const Scene base = DefaultScene();
  for (std::int64_t i : {0, 7, 123456}) {
    const DatasetFrame a = DrawDatasetFrame(spec, base, 11, i);
    const DatasetFrame b = DrawDatasetFrame(spec, base, 11, i);
    EXPECT_EQ(SceneToYaml(a.scene), SceneToYaml(b.scene));
    EXPECT_TRUE(a.T_base_effector.isApprox(b.T_base_effector, 0.0));
    EXPECT_EQ(a.camera_placement, b.camera_placement);
    EXPECT_EQ(a.split, b.split);
    // Another seed, another frame.
    EXPECT_NE(SceneToYaml(DrawDatasetFrame(spec, base, 12, i).scene), SceneToYaml(a.scene));
  }
  // Every drawn pose lies inside the drawn platform's workspace.
  for (std::int64_t i = 0; i < 20; ++i) {
    const DatasetFrame f = DrawDatasetFrame(spec, base, 3, i);
    WorkspaceLimits limits;
    limits.stroke_margin_m = 0.0;
    EXPECT_EQ(WorkspaceViolation(f.scene.platform, f.T_base_effector, limits), "") << "frame " << i;
    EXPECT_EQ(ValidateScene(f.scene), "") << "frame " << i;
  }
}

TEST(DatasetSpec, SceneSourceKeepsTheBasePlatform) {
  DatasetSpec spec = ParseDatasetSpec("platform: {source: scene}\n", "s.yaml");
  const Scene base = DefaultScene();
  const DatasetFrame f = DrawDatasetFrame(spec, base, 5, 3);
  for (int j = 0; j < 6; ++j) EXPECT_TRUE(f.scene.platform.A_in_base(j).isApprox(base.platform.A_in_base(j), 0.0));
  EXPECT_EQ(f.scene.cameras.size(), base.cameras.size());
  EXPECT_FALSE(f.T_base_effector.isApprox(base.platform.T_base_effector_home(), 1e-12));
}

TEST(DatasetSpec, SplitIsStableAndHasItsFractions) {
  const DatasetSpec spec;
  DatasetSpec other = ParseDatasetSpec("platform: {size_m: [0.2, 0.2]}\n", "o.yaml");
  std::map<std::string, int> n;
  const int N = 20000;
  for (int i = 0; i < N; ++i) {
    const std::string s = DatasetSplit(spec, 9, i);
    ++n[s];
    ASSERT_EQ(s, DatasetSplit(other, 9, i));  // the spec's draws do not move a frame's split
  }
  // Binomial: sd of the train fraction sqrt(0.8 * 0.2 / N) = 0.0028; 5 sd.
  EXPECT_NEAR(n["train"] / double(N), 0.8, 0.015);
  EXPECT_NEAR(n["val"] / double(N), 0.1, 0.011);
  EXPECT_NEAR(n["test"] / double(N), 0.1, 0.011);
}

// 200 frames of the default spec cover its ranges: each drawn quantity spans
// most of its range (a uniform draw of 200 leaves on average 1/201 of the
// range empty at each end, 5 % at an end has probability 0.95^200 = 3.5e-5).
TEST(DatasetSpec, TwoHundredFramesCoverTheSpec) {
  const DatasetSpec spec;
  const Scene base = DefaultScene();
  struct Drawn {
    double lo = 1e300, hi = -1e300;
    void Add(double v) {
      lo = std::min(lo, v);
      hi = std::max(hi, v);
    }
  };
  std::map<std::string, Drawn> drawn;
  std::map<std::string, int> textures, bits, cameras;
  int distorted = 0, non_planar = 0;
  for (int i = 0; i < 200; ++i) {
    const DatasetFrame f = DrawDatasetFrame(spec, base, 21, i);
    const Platform& p = f.scene.platform;
    double r = 0.0;
    for (int j = 0; j < 6; ++j) r += p.A_in_base(j).head<2>().norm() / 6.0;
    drawn["size_m"].Add(2.0 * r);
    drawn["leg_radius_fraction"].Add(p.leg().radius_m / r);
    const Camera& cam = f.scene.cameras[static_cast<size_t>(f.camera_placement)];
    drawn["focal_length_mm"].Add(cam.intrinsics.fx * spec.scene.pixel_pitch_um * 1e-3);
    distorted += cam.intrinsics.has_distortion();
    bool np = false;
    for (int j = 0; j < 6; ++j) np = np || std::abs(p.A_in_base(j).z()) > 0.0;
    non_planar += np;
    drawn["exposure_photons"].Add(f.scene.sensor.exposure_photons);
    drawn["defocus_sigma_px"].Add(f.scene.sensor.defocus_sigma_px);
    drawn["vignetting"].Add(f.scene.sensor.vignetting);
    drawn["leg_grey"].Add(f.scene.materials.at("leg_body").base_color_rgb.x());
    drawn["background_grey"].Add(f.scene.materials.at("background").base_color_rgb.x());
    ++textures[f.scene.materials.at("leg_body").texture];
    ++bits[std::to_string(f.scene.sensor.bits)];
    ++cameras[std::to_string(f.scene.cameras.size())];
    const Iso3& home = p.T_base_effector_home();
    drawn["translation_x_fraction"].Add((f.T_base_effector.translation() - home.translation()).x() / r);
  }
  const std::map<std::string, std::pair<double, double>> ranges = {
      {"size_m", {spec.scene.min_size_m, spec.scene.max_size_m}},
      {"leg_radius_fraction", {spec.scene.leg_radius_fraction.min, spec.scene.leg_radius_fraction.max}},
      {"focal_length_mm", {spec.scene.focal_length_mm.min, spec.scene.focal_length_mm.max}},
      {"exposure_photons", {spec.exposure_photons.min, spec.exposure_photons.max}},
      {"defocus_sigma_px", {spec.defocus_sigma_px.min, spec.defocus_sigma_px.max}},
      {"vignetting", {spec.vignetting.min, spec.vignetting.max}},
      {"leg_grey", {spec.scene.leg_grey.min, spec.scene.leg_grey.max}},
      {"background_grey", {spec.scene.background_grey.min, spec.scene.background_grey.max}},
      {"translation_x_fraction", {-spec.translation_half_range_fraction, spec.translation_half_range_fraction}},
  };
  std::printf("%-24s %12s %12s %12s %12s\n", "quantity", "spec min", "spec max", "drawn min", "drawn max");
  for (const auto& [name, range] : ranges) {
    const Drawn& d = drawn[name];
    std::printf("%-24s %12.5g %12.5g %12.5g %12.5g\n", name.c_str(), range.first, range.second, d.lo, d.hi);
    const double width = range.second - range.first;
    // The workspace trims the pose box and the focal draw is 1 in 3-6 cameras: those at 15 %, the rest at 5 %.
    const double slack = name == "translation_x_fraction" ? 0.15 : 0.05;
    if (name == "size_m") {  // log-uniform
      EXPECT_LT(std::log(d.lo / range.first), slack * std::log(range.second / range.first));
      EXPECT_LT(std::log(range.second / d.hi), slack * std::log(range.second / range.first));
    } else {
      EXPECT_LT(d.lo - range.first, slack * width) << name;
      EXPECT_LT(range.second - d.hi, slack * width) << name;
    }
    EXPECT_GE(d.lo, range.first - 1e-12) << name;
    EXPECT_LE(d.hi, range.second + 1e-12) << name;
  }
  std::printf("distorted %d/200, non-planar %d/200, leg textures none %d brushed %d noise %d, cameras 3..6: %d %d %d %d\n",
              distorted, non_planar, textures["none"], textures["brushed"], textures["noise"], cameras["3"],
              cameras["4"], cameras["5"], cameras["6"]);
  // Probabilities 1/2 over 200: 5 sd of a binomial is 35.
  EXPECT_NEAR(distorted, 100, 35);
  EXPECT_NEAR(non_planar, 100, 35);
  for (const char* t : {"none", "brushed", "noise"}) EXPECT_GT(textures[t], 30) << t;
  for (const char* c : {"3", "4", "5", "6"}) EXPECT_GT(cameras[c], 20) << c;
  EXPECT_EQ(bits["8"], 200);
}

}  // namespace
}  // namespace sgcal
