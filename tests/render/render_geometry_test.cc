// The renderer's geometry against the analytic ground truth, measured
// independently of vision/: on flat, noise-free renders a pixel is
// bg + coverage (leg - bg), so summing the coverage of the pixels of one row
// (or column) across an outline gives the edge's crossing of that row's
// centre line exactly (the area of a half-plane inside a unit strip is its
// width at mid-height). Rows are used where the outside is uniform background
// and the inside is the leg's body, away from the section's ends.
#include <cmath>
#include <cstdio>

#include <gtest/gtest.h>

#include "render/ground_truth.h"
#include "render/renderer.h"
#include "scenes/kinematics.h"
#include "scenes/random_scene.h"
#include "tests/test_util.h"

namespace sgcal {
namespace {

struct LineStats {
  int rows = 0;
  double mean_px = 0.0, rms_px = 0.0;
};

// Signed offsets (px, along the line normal) of the rendered edge from the analytic line.
LineStats MeasureOutline(const RenderedImage& img, const LegTruth& leg, int i) {
  const Eigen::Vector3d l = leg.image.lines_px[static_cast<size_t>(i)];
  const auto& seg = leg.image.segments_px[static_cast<size_t>(i)];
  const auto& other = leg.image.lines_px[static_cast<size_t>(1 - i)];
  const float leg_value = kFlatValues[kLegBody];
  // Inside of the leg: the side of line i where the other outline's segment lies.
  const Vec2 mid_other = 0.5 * (leg.image.segments_px[static_cast<size_t>(1 - i)][0] + leg.image.segments_px[static_cast<size_t>(1 - i)][1]);
  const double inside_sign = (l.x() * mid_other.x() + l.y() * mid_other.y() + l.z()) > 0 ? 1.0 : -1.0;
  const bool by_rows = std::abs(l.x()) >= std::abs(l.y());  // the line is closer to vertical
  const Vec2 dir = (seg[1] - seg[0]).normalized();
  const double len = (seg[1] - seg[0]).norm();
  auto at = [&](int u, int v) -> float {
    if (u < 0 || v < 0 || u >= img.width || v >= img.height) return -1.0f;
    return img.value[static_cast<size_t>(v) * static_cast<size_t>(img.width) + static_cast<size_t>(u)];
  };
  std::vector<double> offsets;
  // Walk the segment in steps of one row (or column), clear of its ends by twice the leg's
  // imaged diameter: there the end caps, the adapter and the joint balls (wider than the leg) meet it.
  const double along_step = by_rows ? 1.0 / std::abs(dir.y()) : 1.0 / std::abs(dir.x());
  const Vec2 mid = 0.5 * (seg[0] + seg[1]);
  const double width_px = std::abs(other.x() * mid.x() + other.y() * mid.y() + other.z());
  const double margin = std::max(4.0 * along_step, 2.0 * width_px);
  for (double t = margin; t < len - margin; t += along_step) {
    const Vec2 p = seg[0] + t * dir;
    const int fixed = static_cast<int>(std::lround(by_rows ? p.y() : p.x()));
    // Crossing of the row v = fixed (or column u = fixed) with the analytic line.
    const double cross = by_rows ? -(l.y() * fixed + l.z()) / l.x() : -(l.x() * fixed + l.z()) / l.y();
    const int c0 = static_cast<int>(std::floor(cross)) - 3, c1 = c0 + 7;
    // +1 when the leg lies towards increasing u (or v).
    const double grad = by_rows ? l.x() : l.y();
    const int inward = (grad * inside_sign > 0) ? +1 : -1;
    auto px_at = [&](int c, int f) { return by_rows ? at(c, f) : at(f, c); };
    auto px = [&](int c) { return px_at(c, fixed); };
    const int out_a = inward > 0 ? c0 : c1, out_b = inward > 0 ? c0 + 1 : c1 - 1;
    const int in_a = inward > 0 ? c1 : c0, in_b = inward > 0 ? c1 - 1 : c0 + 1;
    const float bg = px(out_a);
    if (bg < 0.0f || std::abs(bg - leg_value) < 0.05f) continue;
    // The background must be uniform around this row too (no other part's edge crossing the window).
    bool uniform = true;
    for (int f = fixed - 2; f <= fixed + 2; ++f)
      uniform = uniform && std::abs(px_at(out_a, f) - bg) <= 1e-6f && std::abs(px_at(out_b, f) - bg) <= 1e-6f;
    if (!uniform) continue;
    const int bg_material = [&] {
      const int u = by_rows ? out_a : fixed, v = by_rows ? fixed : out_a;
      return static_cast<int>(img.material[static_cast<size_t>(v) * static_cast<size_t>(img.width) + static_cast<size_t>(u)]);
    }();
    // Only this leg's body and one background part in the window (a body crossing behind has the
    // same flat value, a joint ball lies between): the renderer's masks reject such rows; they are
    // never used to measure.
    bool alone = true;
    for (int f = fixed - 2; f <= fixed + 2 && alone; ++f)
      for (int cc = c0 - 2; cc <= c1 + 2 && alone; ++cc) {
        const int u = by_rows ? cc : f, v = by_rows ? f : cc;
        if (u < 0 || v < 0 || u >= img.width || v >= img.height) continue;
        const size_t at_px = static_cast<size_t>(v) * static_cast<size_t>(img.width) + static_cast<size_t>(u);
        const int m = img.mask[at_px];
        alone = (m == 0 || m == leg.index) && (img.material[at_px] == bg_material || img.material[at_px] == kLegBody);
      }
    if (!alone) continue;
    if (std::abs(px(in_a) - leg_value) > 1e-6f || std::abs(px(in_b) - leg_value) > 1e-6f) continue;
    double coverage = 0.0;
    for (int c = c0; c <= c1; ++c) coverage += static_cast<double>((px(c) - bg) / (leg_value - bg));
    const double edge = inward > 0 ? (c1 + 0.5) - coverage : (c0 - 0.5) + coverage;
    offsets.push_back((edge - cross) * std::abs(grad) * (inward > 0 ? 1 : -1));  // >0: the rendered edge lies inside
  }
  LineStats s;
  s.rows = static_cast<int>(offsets.size());
  for (double o : offsets) s.mean_px += o;
  if (s.rows) s.mean_px /= s.rows;
  for (double o : offsets) s.rms_px += o * o;
  if (s.rows) s.rms_px = std::sqrt(s.rms_px / s.rows);
  return s;
}

struct GeometryFigures {
  int lines = 0, rows = 0;
  double worst_mean = 0.0, worst_rms = 0.0, sum_mean = 0.0;
};

// Every observed leg's outlines in every camera at every pose, at the renderer's default settings.
GeometryFigures MeasureScene(Renderer& renderer, const Scene& scene, const std::vector<Iso3>& poses) {
  GeometryFigures g;
  for (size_t c = 0; c < scene.cameras.size(); ++c) {
    const Camera& cam = scene.cameras[c];
    for (size_t k = 0; k < poses.size(); ++k) {
      const RenderedImage img = renderer.Render(scene, cam, cam.intrinsics, poses[k]);
      const FrameTruth truth = ComputeFrameTruth(scene, static_cast<int>(c), static_cast<int>(k), 0, poses[k],
                                                 InverseKinematics(scene.platform, poses[k]).encoder_m);
      for (int leg : cam.observed_legs) {
        const LegTruth& t = truth.legs[static_cast<size_t>(leg - 1)];
        if (!t.in_view) continue;
        for (int i = 0; i < 2; ++i) {
          const LineStats s = MeasureOutline(img, t, i);
          if (s.rows < 40) continue;  // mostly against other parts in this view
          ++g.lines;
          g.rows += s.rows;
          g.sum_mean += s.mean_px;
          g.worst_mean = std::max(g.worst_mean, std::abs(s.mean_px));
          g.worst_rms = std::max(g.worst_rms, s.rms_px);
        }
      }
    }
  }
  return g;
}

RenderOptions DefaultFlat() {
  RenderOptions o;  // the defaults: one pass, exact coverage of the legs' silhouettes
  o.shading = Shading::kFlat;
  o.masks = true;
  return o;
}

// At the renderer's default settings (one pass, exact coverage of the legs'
// silhouettes), over every pose of the default scene's plan and every placement.
// Supersampled instead (16 point samples per pixel, the former default):
// worst line 0.019 px mean, 0.047 px RMS; 64: 0.0022, 0.019; 256: 0.001, 0.008.
TEST(RenderGeometryTest, FlatSilhouettesLieOnTheAnalyticLines) {
  const Scene scene = DefaultScene();
  Renderer renderer(DefaultFlat());
  std::vector<Iso3> poses = ResolvePosePlan(scene.platform, scene.pose_plan, 11);
  poses.push_back(scene.platform.T_base_effector_home());
  const GeometryFigures g = MeasureScene(renderer, scene, poses);
  std::printf("[ figures  ] flat, default settings (%d sample/px): %d outline lines, %d rows; mean offset %.2e px "
              "(worst line %.2e px), worst line RMS %.2e px\n",
              renderer.options().samples_per_pixel, g.lines, g.rows, g.sum_mean / std::max(g.lines, 1), g.worst_mean,
              g.worst_rms);
  EXPECT_GE(g.lines, 40);
  EXPECT_LE(g.worst_mean, 0.005);
  EXPECT_LE(g.worst_rms, 0.02);
}

// The same bounds on seeded random platforms (0.1-1.5 m, 3-6 cameras, 4-16 mm
// lenses; distortion set to zero: the flat render is the pinhole image).
TEST(RenderGeometryTest, FlatSilhouettesLieOnTheAnalyticLinesOnRandomScenes) {
  Renderer renderer(DefaultFlat());
  GeometryFigures all;
  for (std::uint64_t seed = 1; seed <= 4; ++seed) {
    Scene scene = RandomScene(seed);
    for (Camera& cam : scene.cameras) cam.intrinsics.distortion = {0, 0, 0, 0, 0};
    PosePlan plan = scene.pose_plan;
    plan.count = 2;
    const GeometryFigures g = MeasureScene(renderer, scene, ResolvePosePlan(scene.platform, plan, seed));
    std::printf("[ figures  ] random scene %d: %d lines, worst line mean %.2e px, worst line RMS %.2e px\n",
                static_cast<int>(seed), g.lines, g.worst_mean, g.worst_rms);
    all.lines += g.lines;
    all.worst_mean = std::max(all.worst_mean, g.worst_mean);
    all.worst_rms = std::max(all.worst_rms, g.worst_rms);
  }
  EXPECT_GE(all.lines, 40);
  EXPECT_LE(all.worst_mean, 0.005);
  EXPECT_LE(all.worst_rms, 0.02);
}

}  // namespace
}  // namespace sgcal
