// The pre-render contrast check: outline contrast at the home pose against
// the sensor noise, so that a scene whose legs cannot be seen fails in
// seconds instead of after minutes of rendering.
#include "render/contrast_check.h"

#include <cmath>
#include <cstdio>

#include <gtest/gtest.h>

#include "scenes/default_scene.h"
#include "scenes/errors.h"

namespace sgcal {
namespace {

Scene WithLightsScaled(Scene scene, double factor) {
  for (Light& l : scene.lights) l.intensity *= factor;
  return scene;
}

TEST(ContrastCheckTest, DefaultSceneLegsStandWellOutOfTheNoise) {
  const Scene scene = DefaultScene();
  const ContrastReport r = CheckOutlineContrast(scene);
  ASSERT_EQ(r.legs.size(), 12u);  // 3 cameras x 4 observed legs
  int measured = 0;
  for (const LegContrast& lc : r.legs) {
    if (!lc.measured) continue;
    ++measured;
    std::printf("camera %d leg %d: contrast %.1f DN, noise %.2f DN, ratio %.0f\n", lc.camera, lc.leg, lc.contrast_dn,
                lc.noise_dn, lc.ratio());
    EXPECT_GT(lc.ratio(), 5.0) << "camera " << lc.camera << " leg " << lc.leg;
    EXPECT_GT(lc.noise_dn, 0.2);  // at least the 8 e- dark noise, 0.2 DN
  }
  EXPECT_GE(measured, 9);
  EXPECT_TRUE(r.warnings.empty()) << r.warnings.front();
}

// Radiance, and the mean signal above the black level, are linear in the
// lights' intensity (no clipping at these levels, gamma 1), so halving every
// light halves every contrast.
TEST(ContrastCheckTest, ContrastIsLinearInTheLightIntensity) {
  const Scene scene = DefaultScene();
  const ContrastReport full = CheckOutlineContrast(scene);
  const ContrastReport half = CheckOutlineContrast(WithLightsScaled(scene, 0.5));
  ASSERT_EQ(full.legs.size(), half.legs.size());
  for (size_t i = 0; i < full.legs.size(); ++i) {
    if (!full.legs[i].measured) continue;
    ASSERT_TRUE(half.legs[i].measured);
    EXPECT_NEAR(half.legs[i].contrast_dn / full.legs[i].contrast_dn, 0.5, 0.01) << i;
    EXPECT_LT(half.legs[i].noise_dn, full.legs[i].noise_dn);  // less shot noise at a lower level
  }
}

TEST(ContrastCheckTest, DimLegsWarnNamingLegAndCameraAndNoLightIsRefused) {
  const Scene scene = DefaultScene();
  // Dim enough that some legs fall under 5x the noise while one per camera stays above 1x.
  const ContrastReport dim = CheckOutlineContrast(WithLightsScaled(scene, 0.02));
  ASSERT_FALSE(dim.warnings.empty());
  EXPECT_NE(dim.warnings.front().find("on camera cam"), std::string::npos) << dim.warnings.front();
  EXPECT_NE(dim.warnings.front().find("the noise"), std::string::npos) << dim.warnings.front();

  Scene dark = scene;
  dark.lights.clear();
  ContrastCheckOptions o;
  o.scene_file = "dark.yaml";
  try {
    CheckOutlineContrast(dark, o);
    FAIL() << "expected an InputError";
  } catch (const InputError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("dark.yaml: field 'lights'"), std::string::npos) << what;
    EXPECT_NE(what.find("camera cam1"), std::string::npos) << what;
  }
}

TEST(DefaultLightsTest, ScaleWithThePlatform) {
  const Scene scene = DefaultScene();
  EXPECT_NEAR(LightScale(scene.platform), 1.0, 1e-12);
  const std::vector<Light> one = DefaultLights(1.0), two = DefaultLights(2.0);
  ASSERT_EQ(one.size(), scene.lights.size());
  for (size_t i = 0; i < one.size(); ++i) {
    EXPECT_EQ(one[i].position_in_base, scene.lights[i].position_in_base);
    EXPECT_EQ(one[i].intensity, scene.lights[i].intensity);
    EXPECT_NEAR((two[i].position_in_base - 2.0 * one[i].position_in_base).norm(), 0.0, 1e-15);
  }
  // Point: irradiance I / d^2 unchanged when I scales by 4 and d by 2.
  EXPECT_DOUBLE_EQ(two[0].intensity, 4.0 * one[0].intensity);
  // Area: power = radiance x area grows as d^2, radiance unchanged.
  EXPECT_DOUBLE_EQ(two[1].intensity, one[1].intensity);
  EXPECT_DOUBLE_EQ(two[1].width_m, 2.0 * one[1].width_m);
}

}  // namespace
}  // namespace sgcal
