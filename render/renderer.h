// Off-screen rendering of a scene at one pose through one camera.
//
// Projection from K (conventions.md): a camera-frame point (x, y, z) lands at
// u = fx x / z + cx, v = fy y / z + cy, with pixel (0, 0) the centre of the
// top-left pixel. In clip space, for a viewport of W x H,
//   x_c = (2 fx / W) x + (2 (cx + 0.5) / W - 1) z,
//   y_c = -(2 fy / H) y + (1 - 2 (cy + 0.5) / H) z,   w_c = z,
// so GL's pixel centres (i + 0.5 in window coordinates) are sgcal's integer
// pixels, and rows are flipped on read-back to put v down.
//
// Antialiasing, N = samples_per_pixel = 1 (the default): one pass, in which
// each leg cylinder gets the exact area of every pixel inside its silhouette
// (the strip between its two outline lines, closed form in shaders.cc) and is
// blended over what lies behind it, cylinders drawn far to near; the shading
// near an outline is averaged over the covered part by quadrature. Meshed
// parts are point-sampled at the pixel centres.
//
// N > 1: supersampling by accumulation: each of P passes shifts the
// principal point by a sub-pixel offset, renders, and the passes are averaged
// in 32-bit float. With M = 1 there are P = N passes, point-sampled at
// a Hammersley set (x and y projections both stratified in N strata). With
// msaa_samples M = 4 each pass also uses 4-sample MSAA (the analytic
// cylinders are ray-cast per sample) and P = N / 4: about 1.5x faster in
// photoreal shading, but the N samples are then 4 translates of the MSAA
// pattern, whose projections are less uniform (flat-edge RMS at N = 64:
// 0.09 px instead of 0.019 px). A pixel's value is the mean of its N point
// samples: in flat shading exactly background + coverage_N x (part -
// background), coverage_N the sampled coverage.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "render/gl_context.h"
#include "render/scene_mesh.h"
#include "scenes/scene.h"

namespace sgcal {

enum class Shading { kPhotoreal, kFlat };
const char* ToString(Shading shading);
Shading ParseShading(const std::string& name);  // throws InputError

// The constant values of flat shading, per material slot (MaterialSlot order).
inline constexpr float kFlatValues[kNumMaterialSlots] = {1.0f, 0.75f, 0.6f, 0.35f, 0.45f, 0.2f, 0.1f};

struct RenderOptions {
  Shading shading = Shading::kPhotoreal;
  int samples_per_pixel = 1;    // N (>= 1); 1: one pass with exact coverage of the legs' silhouettes
  int msaa_samples = 1;         // M: MSAA samples per pass, 1 or 4 (4 needs N a multiple of 4)
  GlBackend backend = GlBackend::kOsmesa;
  int shadow_map_size = 2048;
  bool depth = false;           // also render camera z (m) per pixel
  bool masks = false;           // also render the leg index (1..6, 0 none) per pixel
  // Work saved without changing a bit of the image (renderer.cc): each leg's ray-casting box drawn
  // through its far faces only, and the floor left out of the shadow maps when neither the camera nor
  // a light is below it. false: without them, for tests that the images are the same.
  bool exact_shortcuts = true;
  // Supersampling near the cylinders' outlines only (with samples_per_pixel = 1): after the one pass with
  // exact coverage, edge_samples point-sampled passes (as samples_per_pixel = edge_samples would draw them)
  // are shaded only at the pixels whose centre lies within edge_band_px of an outline segment of a cylinder,
  // and replace the first pass's values there. 0: off.
  int edge_samples = 0;
  double edge_band_px = 6.0;
  // Photoreal: the environment as a path tracer sees it (shaders.cc, Radiance): metal mirrors the floor,
  // the plates and the sky through the GGX lobe with Fresnel (a dark rim where a leg mirrors the base
  // plate, the low sky or a shadow), Burley's diffuse, the sky's exact irradiance; the intensity across
  // outlines closer to Blender Cycles' (docs/render.md). false (the default): the sky at the normal,
  // whatever the view, the images of before 2026-12-22 bit for bit.
  bool reflections = false;
  MeshOptions mesh;
  std::string Validate() const;  // empty when usable
};

struct RenderedImage {
  int width = 0, height = 0;
  // Row-major, v down. Photoreal: luminance Y of the linear RGB radiance (the
  // sensor is monochrome); flat: the parts' constant values, mixed by coverage.
  std::vector<float> value;
  std::vector<float> depth_m;      // camera z at the pixel centre, 0 for background (if asked)
  std::vector<std::uint8_t> mask;  // leg index at the pixel centre (if asked)
  std::vector<std::uint8_t> material;  // MaterialSlot at the pixel centre (with the mask)
};

// Shadow maps: one per point or area light, looking from the light at
// ShadowTarget (the axis, at half the home pose's height) through a square
// frustum that holds the sphere of ShadowCasterRadius around it: every vertex
// of the casters (the coarse shadow mesh, the floor aside: it shadows only
// what lies below it, or, from a light below it, all), 1 % beyond, and at least 0.7 m (the
// former fixed radius, which left the outer parts of platforms larger than it
// without shadows). Half angle asin(radius / distance), at most asin(0.95)
// when the light is that near. Texels outside the map count as lit.
// The casters: the scene's parts meshed coarsely (48-segment legs: shadows need no exact edge), the
// floor only `with_floor`.
PlatformMesh ShadowCasterMesh(const Scene& scene, const Iso3& T_base_effector, const Iso3& T_camera_base,
                              MeshOptions options, bool with_floor);
Vec3 ShadowTarget(const Platform& platform);
double ShadowCasterRadius(const PlatformMesh& casters, const Vec3& target_in_base);
Eigen::Matrix4f ShadowViewProjection(const Vec3& light_in_base, const Vec3& target_in_base, double radius_m, int size);

// The sub-pixel offsets of the N accumulation passes, each in [-0.5, 0.5).
std::vector<Eigen::Vector2d> SupersamplingOffsets(int n);

// Pass offsets for P passes of M-sample MSAA (the standard pattern, x and y
// stratified in M): x offsets (k - (P - 1) / 2) / (M P), y offsets a
// permutation of them, so that the M P samples have stratified x and y
// projections and their mean at the pixel centre.
std::vector<Eigen::Vector2d> MsaaPassOffsets(int passes, int msaa_samples);

class Renderer {
 public:
  // Creates the GL context; throws RunError when the backend is missing.
  explicit Renderer(const RenderOptions& options);
  ~Renderer();
  Renderer(const Renderer&) = delete;
  Renderer& operator=(const Renderer&) = delete;

  const RenderOptions& options() const { return options_; }
  const GlContext& context() const { return *context_; }

  // Renders `scene`'s platform at T_base_effector through `camera`, whose image
  // has `intrinsics` (the camera's own, or a wider one for distortion).
  // Throws InputError when the resolution exceeds what the backend supports.
  RenderedImage Render(const Scene& scene, const Camera& camera, const PinholeIntrinsics& intrinsics,
                       const Iso3& T_base_effector);

 private:
  struct Gl;
  struct Frame;  // one Render() call's camera, meshes, lights, materials
  void PrepareTargets(int width, int height);
  void DrawShadowMaps(Frame& frame, const Iso3& T_base_effector);
  void SetSharedUniforms(const Frame& frame);
  void DrawScene(const Frame& frame, int program_mode, double cx, double cy);
  // The framebuffer that holds the image; the edge band's passes leave theirs in frame.band_sum instead.
  unsigned AccumulatePasses(Frame& frame, int samples);
  void EdgeBandPasses(Frame& frame, RenderedImage* image);     // edge_samples > 0
  void BandGeometry(Frame& frame, const std::vector<std::uint8_t>& tiles, int tiles_x, int tiles_y);
  RenderedImage ReadBack(const Frame& frame, unsigned image_fbo);
  RenderOptions options_;
  std::unique_ptr<GlContext> context_;
  std::unique_ptr<Gl> gl_;
};

}  // namespace sgcal
