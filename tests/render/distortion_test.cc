#include "render/distortion.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <filesystem>
#include <fstream>

#include <unistd.h>

#include "render/dataset.h"
#include "io/image_io.h"
#include "scenes/kinematics.h"
#include "tests/test_util.h"

namespace sgcal {
namespace {

PinholeIntrinsics Distorted() {
  PinholeIntrinsics k = PinholeIntrinsics::FromFocalLength(6.0, 4 * 4.65, 256, 192);
  k.distortion = {-0.25, 0.08, 0.001, -0.0005, 0.0};
  return k;
}

TEST(DistortionTest, MapInvertsTheDistortionModel) {
  const PinholeIntrinsics k = Distorted();
  const DistortionRemap r = MakeDistortionRemap(k);
  EXPECT_GT(r.wide.width, k.width);  // barrel distortion: the undistorted view is wider
  double worst = 0.0;
  for (int v = 0; v < k.height; v += 7)
    for (int u = 0; u < k.width; u += 7) {
      const double xw = r.map_x.at<float>(v, u), yw = r.map_y.at<float>(v, u);
      // The wide pixel's ray, projected through the distorted camera, lands on (u, v).
      const Vec3 ray((xw - r.wide.cx) / r.wide.fx, (yw - r.wide.cy) / r.wide.fy, 1.0);
      const Vec2 back = k.Project(ray);
      worst = std::max(worst, (back - Vec2(u, v)).norm());
      EXPECT_GE(xw, 1.0);
      EXPECT_LE(xw, r.wide.width - 2.0);
    }
  EXPECT_LT(worst, 2e-3);
}

TEST(DistortionTest, DistortedRenderPutsTheLegsWhereTheModelProjectsThem) {
  Scene scene = DefaultScene();
  for (Camera& c : scene.cameras) c.intrinsics = Distorted();
  scene.pose_plan.count = 1;
  DatasetOptions o;
  o.render.shading = Shading::kFlat;
  o.render.samples_per_pixel = 4;
  o.render.masks = true;
  const auto dir = std::filesystem::temp_directory_path() / ("sgcal_distortion_" + std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  WriteDataset(scene, o, dir.string());
  const std::vector<Iso3> poses = ResolvePosePlan(scene.platform, scene.pose_plan, scene.seed);
  int checked = 0;
  for (const Camera& cam : scene.cameras) {
    const GrayImage mask = ReadGrayImage((dir / "masks" / cam.name / "p000.png").string());
    const LegState legs = InverseKinematics(scene.platform, poses[0]);
    for (int leg : cam.observed_legs) {
      const Vec3& A = scene.platform.A_in_base(leg - 1);
      for (double s = 0.06; s < 0.2; s += 0.03) {
        const Vec3 p = cam.T_camera_base() * (A + s * legs.u_in_base[static_cast<size_t>(leg - 1)]);
        const Vec2 px = cam.intrinsics.Project(p);
        const int u = static_cast<int>(std::lround(px.x())), v = static_cast<int>(std::lround(px.y()));
        if (u < 2 || v < 2 || u >= mask.width - 2 || v >= mask.height - 2) continue;
        const int m = mask.values[static_cast<size_t>(v) * static_cast<size_t>(mask.width) + static_cast<size_t>(u)];
        // The axis point is this leg's, or a leg in front of it.
        if (m == leg) ++checked;
        else EXPECT_NE(m, 0) << cam.name << " leg " << leg << " at " << u << "," << v;
      }
    }
  }
  EXPECT_GT(checked, 30);
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace sgcal
