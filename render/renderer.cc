#include "render/renderer.h"

#include <algorithm>
#include <optional>

#include <cmath>
#include <cstddef>
#include <cstring>

#include <fmt/format.h>
#include <opencv2/imgproc.hpp>

#include "render/shaders.h"
#include "scenes/leg_projection.h"
#include "scenes/errors.h"

namespace sgcal {
namespace {

constexpr double kNear = 0.02, kFar = 20.0;  // the shadow maps'; a frame's far plane reaches its whole scene
constexpr int kMaxLights = 4;
constexpr int kBandTile = 4;  // px: the edge band's passes draw the cylinders over the band's tiles of this size

// Window-space quads (kTileVertex: a_p_camera.xy in normalised device coordinates) over the runs of
// consecutive tiles in each row of tiles [tx0, tx1] x [ty0, ty1] (kBandTile px each, GL rows, a W x H
// viewport) that draw(tx, ty) accepts, two triangles each.
template <typename Draw>
void AppendTileRuns(int W, int H, int tx0, int tx1, int ty0, int ty1, std::int32_t material, std::int32_t leg,
                    const Draw& draw, std::vector<MeshVertex>* out) {
  MeshVertex v{};
  v.material = material;
  v.leg = leg;
  const auto quad = [&](int x0, int y0, int x1, int y1) {  // pixels [x0, x1) x [y0, y1)
    for (const auto& [x, y] : {std::pair{x0, y0}, std::pair{x1, y0}, std::pair{x1, y1}, std::pair{x0, y0},
                               std::pair{x1, y1}, std::pair{x0, y1}}) {
      v.p_camera[0] = static_cast<float>(2.0 * x / W - 1.0);
      v.p_camera[1] = static_cast<float>(2.0 * y / H - 1.0);
      out->push_back(v);
    }
  };
  for (int ty = ty0; ty <= ty1; ++ty)
    for (int tx = tx0, run = -1; tx <= tx1 + 1; ++tx) {  // run: the current run's first tile
      const bool in = tx <= tx1 && draw(tx, ty);
      if (in && run < 0) run = tx;
      if (!in && run >= 0) {
        quad(run * kBandTile, ty * kBandTile, std::min(W, tx * kBandTile), std::min(H, (ty + 1) * kBandTile));
        run = -1;
      }
    }
}

double RadicalInverse2(std::uint32_t i) {
  i = (i << 16) | (i >> 16);
  i = ((i & 0x55555555u) << 1) | ((i & 0xAAAAAAAAu) >> 1);
  i = ((i & 0x33333333u) << 2) | ((i & 0xCCCCCCCCu) >> 2);
  i = ((i & 0x0F0F0F0Fu) << 4) | ((i & 0xF0F0F0F0u) >> 4);
  i = ((i & 0x00FF00FFu) << 8) | ((i & 0xFF00FF00u) >> 8);
  return static_cast<double>(i) * 0x1.0p-32;
}

// Clip-space projection of camera-frame points for a W x H viewport (see renderer.h).
Eigen::Matrix4f ProjectionFromK(double fx, double fy, double cx, double cy, int W, int H, double near_m = kNear,
                                double far_m = kFar) {
  Eigen::Matrix4d P = Eigen::Matrix4d::Zero();
  P(0, 0) = 2.0 * fx / W;
  P(0, 2) = 2.0 * (cx + 0.5) / W - 1.0;
  P(1, 1) = -2.0 * fy / H;
  P(1, 2) = 1.0 - 2.0 * (cy + 0.5) / H;
  P(2, 2) = (far_m + near_m) / (far_m - near_m);
  P(2, 3) = -2.0 * far_m * near_m / (far_m - near_m);
  P(3, 2) = 1.0;
  return P.cast<float>();
}

GLuint Compile(const GlFunctions& gl, GLenum type, const std::vector<const char*>& sources) {
  const GLuint s = gl.CreateShader(type);
  gl.ShaderSource(s, static_cast<GLsizei>(sources.size()), sources.data(), nullptr);
  gl.CompileShader(s);
  GLint ok = 0;
  gl.GetShaderiv(s, GL_COMPILE_STATUS, &ok);
  if (!ok) {
    char log[4096];
    gl.GetShaderInfoLog(s, sizeof log, nullptr, log);
    throw RunError(std::string("renderer: shader does not compile: ") + log);
  }
  return s;
}

GLuint Link(const GlFunctions& gl, const char* vs, const std::vector<const char*>& fs) {
  const GLuint p = gl.CreateProgram();
  const GLuint v = Compile(gl, GL_VERTEX_SHADER, {vs}), f = Compile(gl, GL_FRAGMENT_SHADER, fs);
  gl.AttachShader(p, v);
  gl.AttachShader(p, f);
  gl.LinkProgram(p);
  gl.DeleteShader(v);
  gl.DeleteShader(f);
  GLint ok = 0;
  gl.GetProgramiv(p, GL_LINK_STATUS, &ok);
  if (!ok) {
    char log[4096];
    gl.GetProgramInfoLog(p, sizeof log, nullptr, log);
    throw RunError(std::string("renderer: program does not link: ") + log);
  }
  return p;
}

GLuint MakeTexture(const GlFunctions& gl, GLint internal, GLenum format, GLenum type, int w, int h) {
  GLuint t = 0;
  gl.GenTextures(1, &t);
  gl.BindTexture(GL_TEXTURE_2D, t);
  gl.TexImage2D(GL_TEXTURE_2D, 0, internal, w, h, 0, format, type, nullptr);
  gl.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_NEAREST);
  gl.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
  gl.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
  gl.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
  return t;
}

GLuint MakeFramebuffer(const GlFunctions& gl, GLuint color, GLuint depth) {
  GLuint f = 0;
  gl.GenFramebuffers(1, &f);
  gl.BindFramebuffer(GL_FRAMEBUFFER, f);
  if (color) gl.FramebufferTexture2D(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_TEXTURE_2D, color, 0);
  if (depth) gl.FramebufferTexture2D(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_TEXTURE_2D, depth, 0);
  const GLenum buffers[1] = {color ? GLenum(GL_COLOR_ATTACHMENT0) : GLenum(GL_NONE)};
  gl.DrawBuffers(1, buffers);
  if (gl.CheckFramebufferStatus(GL_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE)
    throw RunError("renderer: framebuffer incomplete");
  return f;
}

void SetMatrix(const GlFunctions& gl, GLuint program, const char* name, const Eigen::Matrix4f& M) {
  gl.UniformMatrix4fv(gl.GetUniformLocation(program, name), 1, GL_FALSE, M.data());  // column-major, as Eigen
}

}  // namespace

const char* ToString(Shading shading) { return shading == Shading::kFlat ? "flat" : "photoreal"; }

Shading ParseShading(const std::string& name) {
  if (name == "flat") return Shading::kFlat;
  if (name == "photoreal") return Shading::kPhotoreal;
  throw InputError("--shading: expected flat or photoreal, got '" + name + "'");
}

std::string RenderOptions::Validate() const {
  if (samples_per_pixel < 1 || samples_per_pixel > 4096)
    return fmt::format("samples_per_pixel: expected 1..4096, got {}", samples_per_pixel);
  if (msaa_samples != 1 && msaa_samples != 4) return fmt::format("msaa_samples: expected 1 or 4, got {}", msaa_samples);
  if (samples_per_pixel % msaa_samples != 0)
    return fmt::format("samples_per_pixel: expected a multiple of msaa_samples ({}), got {}", msaa_samples,
                       samples_per_pixel);
  if (edge_samples < 0 || edge_samples > 4096) return fmt::format("edge_samples: expected 0..4096, got {}", edge_samples);
  if (edge_samples > 0 && (samples_per_pixel != 1 || msaa_samples != 1))
    return fmt::format("edge_samples: expected samples_per_pixel = 1 and msaa_samples = 1 with it, got {} and {}",
                       samples_per_pixel, msaa_samples);
  if (!(edge_band_px > 0.0 && edge_band_px <= 1000.0))
    return fmt::format("edge_band_px: expected in (0, 1000], got {}", edge_band_px);
  if (shadow_map_size < 64 || shadow_map_size > 8192)
    return fmt::format("shadow_map_size: expected 64..8192, got {}", shadow_map_size);
  if (mesh.body_segments < 16) return fmt::format("mesh.body_segments: expected >= 16, got {}", mesh.body_segments);
  return "";
}

std::vector<Eigen::Vector2d> SupersamplingOffsets(int n) {
  std::vector<Eigen::Vector2d> s;
  for (int i = 0; i < n; ++i) {
    // Hammersley: x stratified in n strata, y the base-2 radical inverse (stratified when n is a power of two).
    const double x = (i + 0.5) / n;
    double y = RadicalInverse2(static_cast<std::uint32_t>(i)) + 0.5 / n;
    y -= std::floor(y);
    s.emplace_back(x - 0.5, y - 0.5);
  }
  return s;
}

std::vector<Eigen::Vector2d> MsaaPassOffsets(int passes, int m) {
  std::vector<Eigen::Vector2d> s;
  const double step = 1.0 / (static_cast<double>(m) * passes);
  for (int k = 0; k < passes; ++k) {
    // y: the pass index bit-reversed within the passes (a permutation), for a 2D spread.
    int rev = 0, bits = 0;
    while ((1 << bits) < passes) ++bits;
    for (int b = 0; b < bits; ++b) rev |= ((k >> b) & 1) << (bits - 1 - b);
    const int ky = (1 << bits) == passes ? rev : (k * 7 + 3) % passes;
    s.emplace_back((k - 0.5 * (passes - 1)) * step, (ky - 0.5 * (passes - 1)) * step);
  }
  return s;
}

struct Renderer::Gl {
  GLuint mesh[3] = {}, cylinder[3] = {}, shadow = 0, accumulate = 0;  // [mode]: flat, photoreal, info
  // [mode]: the cylinders' shader with exact coverage (the one pass); cylinder[mode] is point-sampled.
  GLuint cylinder_exact[2] = {};
  GLuint mesh_depth = 0;  // the meshes' depth alone (kSceneVertex, no colour): the depth pre-pass
  GLuint band_depth = 0;  // over the edge band's tiles (kTileVertex)
  GLuint cylinder_tiles[2] = {};  // [mode]: the cylinders' shader over the edge band's tiles (kTileVertex)
  GLuint vao = 0, vbo = 0, shadow_vao = 0, shadow_vbo = 0, empty_vao = 0;
  int width = 0, height = 0;
  GLuint pass_color = 0, pass_depth = 0, pass_fbo = 0, accum_color = 0, accum_fbo = 0, info_color = 0, info_fbo = 0;
  GLuint band = 0;  // R8: 255 in the edge band (edge_samples)
  GLuint ms_color = 0, ms_depth = 0, ms_fbo = 0;  // MSAA pass target, resolved into pass_color
  GLuint shadow_depth[kMaxLights] = {}, shadow_fbo[kMaxLights] = {};
};

Renderer::Renderer(const RenderOptions& options) : options_(options), gl_(std::make_unique<Gl>()) {
  const std::string invalid = options.Validate();
  if (!invalid.empty()) throw InputError("render options: " + invalid);
  context_ = GlContext::Create(options.backend);
  const GlFunctions& gl = context_->gl();
  const char* const mode_headers[3] = {"#version 450 core\n#define SGCAL_MODE 0\n", "#version 450 core\n#define SGCAL_MODE 1\n",
                                       "#version 450 core\n#define SGCAL_MODE 2\n"};
  // RenderOptions::reflections as a constant of the programs (shaders.cc, Radiance), as SGCAL_ANALYTIC below.
  const char* const reflections = options.reflections ? "#define SGCAL_REFLECTIONS 1\n" : "#define SGCAL_REFLECTIONS 0\n";
  for (int m = 0; m < 3; ++m) {
    gl_->mesh[m] = Link(gl, shaders::kSceneVertex, {mode_headers[m], reflections, shaders::kFragmentCommon, shaders::kMeshFragment});
    // Each kind of pass its own cylinder program (SGCAL_ANALYTIC a constant, not a uniform): llvmpipe runs
    // both sides of a branch, so a program for both would run the exact coverage's block, masked, in the
    // point-sampled passes, and theirs in the one pass.
    gl_->cylinder[m] = Link(gl, shaders::kSceneVertex,
                            {mode_headers[m], reflections, "#define SGCAL_ANALYTIC 0\n", shaders::kFragmentCommon, shaders::kCylinderFragment});
    if (m < 2)
      gl_->cylinder_exact[m] = Link(gl, shaders::kSceneVertex, {mode_headers[m], reflections, "#define SGCAL_ANALYTIC 1\n",
                                                                shaders::kFragmentCommon, shaders::kCylinderFragment});
    if (m < 2)
      gl_->cylinder_tiles[m] = Link(gl, shaders::kTileVertex, {mode_headers[m], reflections, "#define SGCAL_ANALYTIC 0\n",
                                                               shaders::kFragmentCommon, shaders::kCylinderFragment});
  }
  gl_->shadow = Link(gl, shaders::kShadowVertex, {shaders::kEmptyFragment});
  gl_->mesh_depth = Link(gl, shaders::kSceneVertex, {shaders::kEmptyFragment});
  gl_->accumulate = Link(gl, shaders::kFullscreenVertex, {shaders::kAccumulateFragment});
  gl_->band_depth = Link(gl, shaders::kTileVertex, {shaders::kBandDepthFragment});
  gl.UseProgram(gl_->band_depth);  // the edge band's mask on its own unit (a sampler2D must not share the shadows')
  gl.Uniform1i(gl.GetUniformLocation(gl_->band_depth, "u_band_mask"), kMaxLights + 1);
  gl.GenVertexArrays(1, &gl_->empty_vao);
  for (auto [vao, vbo] : {std::pair{&gl_->vao, &gl_->vbo}, std::pair{&gl_->shadow_vao, &gl_->shadow_vbo}}) {
    gl.GenVertexArrays(1, vao);
    gl.GenBuffers(1, vbo);
    gl.BindVertexArray(*vao);
    gl.BindBuffer(GL_ARRAY_BUFFER, *vbo);
    const auto stride = static_cast<GLsizei>(sizeof(MeshVertex));
    auto offset = [](size_t o) { return reinterpret_cast<const void*>(o); };
    gl.VertexAttribPointer(0, 3, GL_FLOAT, GL_FALSE, stride, offset(offsetof(MeshVertex, p_camera)));
    gl.VertexAttribPointer(1, 3, GL_FLOAT, GL_FALSE, stride, offset(offsetof(MeshVertex, n_camera)));
    gl.VertexAttribPointer(2, 3, GL_FLOAT, GL_FALSE, stride, offset(offsetof(MeshVertex, p_base)));
    gl.VertexAttribPointer(3, 2, GL_FLOAT, GL_FALSE, stride, offset(offsetof(MeshVertex, tex)));
    gl.VertexAttribIPointer(4, 1, GL_INT, stride, offset(offsetof(MeshVertex, material)));
    gl.VertexAttribIPointer(5, 1, GL_INT, stride, offset(offsetof(MeshVertex, leg)));
    for (GLuint i = 0; i < 6; ++i) gl.EnableVertexAttribArray(i);
  }
  for (int i = 0; i < kMaxLights; ++i) {
    gl_->shadow_depth[i] = MakeTexture(gl, GL_DEPTH_COMPONENT32F, GL_DEPTH_COMPONENT, GL_FLOAT, options.shadow_map_size,
                                       options.shadow_map_size);
    gl.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_LINEAR);
    gl.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_LINEAR);
    gl.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_COMPARE_MODE, GL_COMPARE_REF_TO_TEXTURE);
    gl.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_COMPARE_FUNC, GL_LEQUAL);
    gl_->shadow_fbo[i] = MakeFramebuffer(gl, 0, gl_->shadow_depth[i]);
  }
}

Renderer::~Renderer() = default;  // the context owns every GL object and frees them with it

// What one Render() call draws with: the frame's camera, meshes, lights and materials.
struct Renderer::Frame {
  Frame(const Scene& s, const Camera& c, const PinholeIntrinsics& intrinsics) : scene(s), camera(c), k(intrinsics) {}
  const Scene& scene;
  const Camera& camera;
  const PinholeIntrinsics& k;
  int W = 0, H = 0;
  Iso3 T_camera_base;
  PlatformMesh mesh;
  double far_m = kFar;  // beyond the farthest part of the scene (the floor's corners, the platform, distractors)
  Material materials[kNumMaterialSlots];
  Vec3 env = Vec3::Zero();
  float background = 0.0f;
  bool flat = false;
  int mode = 0;                              // shading program: 0 flat, 1 photoreal (2: depth and masks)
  bool analytic = false;                     // one pass, exact coverage of the cylinders' silhouettes
  bool band = false;                         // the edge band's passes (edge_samples)
  // In the band's passes: the meshed triangles that touch the band's tiles, and per cylinder the tile
  // quads that its image touches (first vertex, count): what the vertex buffer holds in those passes.
  int band_mesh_first = 0, band_mesh_count = 0;
  int reversed_mesh_first = 0;  // the meshes' triangles in reverse order (mesh_vertex_count vertices)
  int band_tiles_first = 0, band_tiles_count = 0;  // quads over all the band's tiles
  int band_box[4] = {0, 0, -1, -1};  // the band's bounding box in GL window pixels (x0, y0, width, height)
  std::vector<float> band_sum;       // the band passes' weighted sum over that box (rows from the bottom)
  std::vector<std::pair<int, int>> band_cylinders;
  std::vector<size_t> far_to_near;           // the cylinders in drawing order
  std::vector<const Light*> lights;          // point and area lights, at most kMaxLights
  Eigen::Matrix4f light_vp[kMaxLights];      // their shadow-map view-projections
  // What the environment's specular term sees in mirror directions (shaders.cc, Incoming): the floor's
  // square, the base plate's top and the effector plate's underside, in the camera frame.
  struct Reflector {
    Vec3 point_camera, normal_camera;
    double size_m = 0.0;
    bool square = false;
    int material = 0;
  };
  std::vector<Reflector> reflectors;
};

RenderedImage Renderer::Render(const Scene& scene, const Camera& camera, const PinholeIntrinsics& k,
                               const Iso3& T_base_effector) {
  context_->MakeCurrent();  // another Renderer's context may be current (each Renderer has its own)
  const GlFunctions& gl = context_->gl();
  const int max_size = context_->max_framebuffer_size();
  if (k.width > max_size || k.height > max_size)
    throw InputError(fmt::format("camera '{}': resolution {}x{} beyond what the {} backend supports ({} px)", camera.name,
                                 k.width, k.height, ToString(context_->backend()), max_size));
  PrepareTargets(k.width, k.height);
  Frame f(scene, camera, k);
  f.W = k.width;
  f.H = k.height;
  f.T_camera_base = camera.T_camera_base();
  f.analytic = options_.samples_per_pixel == 1 && options_.msaa_samples == 1;
  MeshOptions mesh_options = options_.mesh;
  if (f.analytic) mesh_options.impostor_margin_per_m = 1.5 / std::min(k.fx, k.fy);
  f.mesh = BuildPlatformMesh(scene.platform, T_base_effector, f.T_camera_base, mesh_options, scene.distractors);
  // Far to near, so that each cylinder's partly covered pixels blend over what lies behind it.
  f.far_to_near.resize(f.mesh.cylinders.size());
  for (size_t i = 0; i < f.far_to_near.size(); ++i) f.far_to_near[i] = i;
  std::stable_sort(f.far_to_near.begin(), f.far_to_near.end(), [&f](size_t a, size_t b) {
    const auto mid = [&f](size_t i) {
      const CylinderImpostor& c = f.mesh.cylinders[i];
      return (c.start_camera + 0.5 * c.length_m * c.u_camera).norm();
    };
    return mid(a) > mid(b);
  });
  for (const MeshVertex& v : f.mesh.vertices)  // 1.25 x the farthest vertex (impostor boxes included)
    f.far_m = std::max(f.far_m, 1.25 * static_cast<double>(v.p_camera[2]));
  Gl& g = *gl_;
  gl.BindVertexArray(g.vao);
  gl.BindBuffer(GL_ARRAY_BUFFER, g.vbo);
  // After the frame's vertices, its meshes' triangles again in reverse order, for the depth pre-pass's
  // shading (DrawScene: the one photoreal pass).
  if (options_.exact_shortcuts && f.analytic && options_.shading == Shading::kPhotoreal) {
    const size_t n_vertices = f.mesh.vertices.size(), n_mesh = static_cast<size_t>(f.mesh.mesh_vertex_count);
    f.mesh.vertices.resize(n_vertices + n_mesh);
    for (size_t t = 0; t + 2 < n_mesh; t += 3)
      for (size_t i = 0; i < 3; ++i) f.mesh.vertices[n_vertices + n_mesh - 3 - t + i] = f.mesh.vertices[t + i];
    f.reversed_mesh_first = static_cast<int>(n_vertices);
  }
  gl.BufferData(GL_ARRAY_BUFFER, static_cast<GLsizeiptr>(f.mesh.vertices.size() * sizeof(MeshVertex)),
                f.mesh.vertices.data(), GL_STREAM_DRAW);

  // Materials in slot order; parts the scene leaves out get a neutral grey.
  for (int i = 0; i < kNumMaterialSlots; ++i) {
    const auto it = scene.materials.find(MaterialParts()[static_cast<size_t>(i)]);
    if (it != scene.materials.end()) f.materials[i] = it->second;
  }
  f.flat = options_.shading == Shading::kFlat;
  f.mode = f.flat ? 0 : 1;
  for (const Light& l : scene.lights)
    if (l.type == Light::Type::kEnvironment) f.env += l.intensity * l.color_rgb;
  const Vec3 rgb_to_y(0.2126, 0.7152, 0.0722);
  f.background = f.flat ? kFlatValues[kBackground]
                        : static_cast<float>(f.materials[kBackground].base_color_rgb.cwiseProduct(f.env).dot(rgb_to_y));
  for (const Light& l : scene.lights)
    if (l.type != Light::Type::kEnvironment && f.lights.size() < kMaxLights) f.lights.push_back(&l);
  if (!f.flat && !f.lights.empty()) DrawShadowMaps(f, T_base_effector);
  {
    const Platform& platform = scene.platform;
    const double joint_r = platform.leg().joint_radius_m;
    const auto add = [&f](const Vec3& point_base, const Vec3& normal_base, double size_m, bool square, int material) {
      f.reflectors.push_back({f.T_camera_base * point_base, f.T_camera_base.linear() * normal_base, size_m, square, material});
    };
    if (options_.mesh.floor) add(Vec3(0, 0, FloorHeight(platform)), Vec3::UnitZ(), options_.mesh.floor_half_size_m, true, kFloor);
    add(Vec3(0, 0, -joint_r), Vec3::UnitZ(), platform.plates().base_radius_m, false, kBasePlate);
    add(T_base_effector * Vec3(0, 0, joint_r), -(T_base_effector.linear() * Vec3::UnitZ()),
        platform.plates().effector_radius_m, false, kEffectorPlate);
  }
  SetSharedUniforms(f);
  const unsigned image_fbo = AccumulatePasses(f, options_.samples_per_pixel);
  RenderedImage out = ReadBack(f, image_fbo);
  if (options_.edge_samples > 0) EdgeBandPasses(f, &out);
  const GLenum error = gl.GetError();
  if (error != GL_NO_ERROR) throw RunError(fmt::format("renderer: OpenGL error 0x{:x}", error));
  return out;
}

// Render targets of the image size, made again only when it changes.
void Renderer::PrepareTargets(int W, int H) {
  const GlFunctions& gl = context_->gl();
  Gl& g = *gl_;
  if (g.width != W || g.height != H) {
    if (g.pass_fbo) {
      const GLuint fbos[3] = {g.pass_fbo, g.accum_fbo, g.info_fbo};
      gl.DeleteFramebuffers(3, fbos);
      const GLuint textures[5] = {g.pass_color, g.pass_depth, g.accum_color, g.info_color, g.band};
      gl.DeleteTextures(5, textures);
    }
    g.pass_color = MakeTexture(gl, GL_R32F, GL_RED, GL_FLOAT, W, H);
    g.pass_depth = MakeTexture(gl, GL_DEPTH_COMPONENT32F, GL_DEPTH_COMPONENT, GL_FLOAT, W, H);
    g.pass_fbo = MakeFramebuffer(gl, g.pass_color, g.pass_depth);
    g.info_color = MakeTexture(gl, GL_RGBA32F, GL_RGBA, GL_FLOAT, W, H);
    g.info_fbo = MakeFramebuffer(gl, g.info_color, g.pass_depth);
    if (options_.msaa_samples > 1) {
      if (g.ms_fbo) {
        gl.DeleteFramebuffers(1, &g.ms_fbo);
        const GLuint rbs[2] = {g.ms_color, g.ms_depth};
        gl.DeleteRenderbuffers(2, rbs);
      }
      gl.GenRenderbuffers(1, &g.ms_color);
      gl.BindRenderbuffer(GL_RENDERBUFFER, g.ms_color);
      gl.RenderbufferStorageMultisample(GL_RENDERBUFFER, options_.msaa_samples, GL_R32F, W, H);
      gl.GenRenderbuffers(1, &g.ms_depth);
      gl.BindRenderbuffer(GL_RENDERBUFFER, g.ms_depth);
      gl.RenderbufferStorageMultisample(GL_RENDERBUFFER, options_.msaa_samples, GL_DEPTH_COMPONENT32F, W, H);
      gl.GenFramebuffers(1, &g.ms_fbo);
      gl.BindFramebuffer(GL_FRAMEBUFFER, g.ms_fbo);
      gl.FramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER, g.ms_color);
      gl.FramebufferRenderbuffer(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_RENDERBUFFER, g.ms_depth);
      if (gl.CheckFramebufferStatus(GL_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE)
        throw RunError("renderer: multisample framebuffer incomplete");
    }
    g.accum_color = MakeTexture(gl, GL_R32F, GL_RED, GL_FLOAT, W, H);
    g.accum_fbo = MakeFramebuffer(gl, g.accum_color, 0);
    g.band = MakeTexture(gl, GL_R8, GL_RED, GL_UNSIGNED_BYTE, W, H);
    g.width = W;
    g.height = H;
  }
}

// Shadow maps, one per point or area light, from the light towards the
// platform, drawn from ShadowCasterMesh.
void Renderer::DrawShadowMaps(Frame& f, const Iso3& T_base_effector) {
  const GlFunctions& gl = context_->gl();
  Gl& g = *gl_;
  const Scene& scene = f.scene;
  // The floor fills every shadow map (half of their cost) but can only shadow what lies below it, which
  // a camera above it does not see: left out unless the camera or a light is below it.
  const double floor_z = FloorHeight(scene.platform);
  bool with_floor = !options_.exact_shortcuts || f.camera.T_base_camera.translation().z() <= floor_z;
  for (const Light* l : f.lights) with_floor = with_floor || l->position_in_base.z() <= floor_z;
  const PlatformMesh shadow_mesh = ShadowCasterMesh(scene, T_base_effector, f.T_camera_base, options_.mesh, with_floor);
  gl.BindBuffer(GL_ARRAY_BUFFER, g.shadow_vbo);
  gl.BufferData(GL_ARRAY_BUFFER, static_cast<GLsizeiptr>(shadow_mesh.vertices.size() * sizeof(MeshVertex)),
                shadow_mesh.vertices.data(), GL_STREAM_DRAW);
  gl.BindVertexArray(g.shadow_vao);
  gl.UseProgram(g.shadow);
  gl.Enable(GL_DEPTH_TEST);
  gl.DepthFunc(GL_LESS);
  gl.Disable(GL_BLEND);
  gl.Enable(GL_POLYGON_OFFSET_FILL);
  gl.PolygonOffset(2.0f, 4.0f);
  const Vec3 target = ShadowTarget(scene.platform);
  const double radius_m = ShadowCasterRadius(shadow_mesh, target);
  const int S = options_.shadow_map_size;
  for (size_t i = 0; i < f.lights.size(); ++i) {
    f.light_vp[i] = ShadowViewProjection(f.lights[i]->position_in_base, target, radius_m, S);
    gl.BindFramebuffer(GL_FRAMEBUFFER, g.shadow_fbo[i]);
    gl.Viewport(0, 0, S, S);
    gl.Clear(GL_DEPTH_BUFFER_BIT);
    SetMatrix(gl, g.shadow, "u_light_vp", f.light_vp[i]);
    gl.DrawArrays(GL_TRIANGLES, 0, static_cast<GLsizei>(shadow_mesh.vertices.size()));
  }
  gl.Disable(GL_POLYGON_OFFSET_FILL);
}

PlatformMesh ShadowCasterMesh(const Scene& scene, const Iso3& T_base_effector, const Iso3& T_camera_base,
                              MeshOptions options, bool with_floor) {
  options.analytic_legs = false;
  options.body_segments = options.rod_segments = 48;
  options.floor = with_floor;
  return BuildPlatformMesh(scene.platform, T_base_effector, T_camera_base, options, scene.distractors);
}

Vec3 ShadowTarget(const Platform& platform) {
  return Vec3(0.0, 0.0, 0.5 * platform.T_base_effector_home().translation().z());
}

double ShadowCasterRadius(const PlatformMesh& casters, const Vec3& target_in_base) {
  double r2 = 0.0;
  for (const MeshVertex& v : casters.vertices)
    if (v.material != kFloor)
      r2 = std::max(r2, (Vec3(v.p_base[0], v.p_base[1], v.p_base[2]) - target_in_base).squaredNorm());
  return std::max(0.7, 1.01 * std::sqrt(r2));
}

Eigen::Matrix4f ShadowViewProjection(const Vec3& light_in_base, const Vec3& target_in_base, double radius_m, int size) {
  const Vec3& eye = light_in_base;
  const auto T_base_light = LookAt(eye, target_in_base,
                                   std::abs((target_in_base - eye).normalized().z()) > 0.99 ? Vec3::UnitX() : Vec3::UnitZ());
  SGCAL_CHECK(T_base_light.has_value(), "light at the platform centre");
  const double d = (target_in_base - eye).norm();
  const double half = std::asin(std::min(0.95, radius_m / d));
  const double focal = 0.5 * size / std::tan(half);
  return ProjectionFromK(focal, focal, 0.5 * (size - 1), 0.5 * (size - 1), size, size) *
         T_base_light->inverse().matrix().cast<float>();
}

// RenderOptions::reflections: the GGX lobe's mirror directions per pixel in the one pass with exact
// coverage, and per supersampling pass (rotated from pass to pass, so that N passes average 2 N).
constexpr int kEnvSamplesOnePass = 8, kEnvSamplesPerPass = 2;

// Uniforms shared by the mesh and cylinder programs: materials, lights, camera.
void Renderer::SetSharedUniforms(const Frame& f) {
  const GlFunctions& gl = context_->gl();
  Gl& g = *gl_;
  const Eigen::Matrix3f R_base_camera = f.camera.T_base_camera.linear().cast<float>();
  for (const GLuint program : {g.mesh[f.mode], g.cylinder[f.mode], g.cylinder_exact[f.mode], g.cylinder_tiles[f.mode],
                               g.mesh[2], g.cylinder[2]}) {
    gl.UseProgram(program);
    gl.Uniform1fv(gl.GetUniformLocation(program, "u_flat_value"), kNumMaterialSlots, kFlatValues);
    float base_color[3 * kNumMaterialSlots], metallic[kNumMaterialSlots], roughness[kNumMaterialSlots];
    GLint texture[kNumMaterialSlots];
    for (int i = 0; i < kNumMaterialSlots; ++i) {
      for (int c = 0; c < 3; ++c) base_color[3 * i + c] = static_cast<float>(f.materials[i].base_color_rgb[c]);
      metallic[i] = static_cast<float>(f.materials[i].metallic);
      roughness[i] = static_cast<float>(f.materials[i].roughness);
      const std::string& t = f.materials[i].texture;
      texture[i] = t == "brushed" ? 1 : t == "checker" ? 2 : t == "noise" ? 3 : 0;
    }
    gl.Uniform3fv(gl.GetUniformLocation(program, "u_base_color"), kNumMaterialSlots, base_color);
    gl.Uniform1fv(gl.GetUniformLocation(program, "u_metallic"), kNumMaterialSlots, metallic);
    gl.Uniform1fv(gl.GetUniformLocation(program, "u_roughness"), kNumMaterialSlots, roughness);
    gl.Uniform1iv(gl.GetUniformLocation(program, "u_texture"), kNumMaterialSlots, texture);
    gl.Uniform1i(gl.GetUniformLocation(program, "u_num_lights"), f.flat ? 0 : static_cast<GLint>(f.lights.size()));
    gl.Uniform3f(gl.GetUniformLocation(program, "u_env_radiance"), static_cast<float>(f.env.x()), static_cast<float>(f.env.y()),
                 static_cast<float>(f.env.z()));
    gl.UniformMatrix3fv(gl.GetUniformLocation(program, "u_R_base_camera"), 1, GL_FALSE, R_base_camera.data());
    const Vec3 t_base_camera = f.camera.T_base_camera.translation();
    gl.Uniform3f(gl.GetUniformLocation(program, "u_t_base_camera"), static_cast<float>(t_base_camera.x()),
                 static_cast<float>(t_base_camera.y()), static_cast<float>(t_base_camera.z()));
    gl.Uniform1i(gl.GetUniformLocation(program, "u_num_reflectors"), static_cast<GLint>(f.reflectors.size()));
    gl.Uniform1i(gl.GetUniformLocation(program, "u_env_samples"), f.analytic ? kEnvSamplesOnePass : kEnvSamplesPerPass);
    gl.Uniform2f(gl.GetUniformLocation(program, "u_env_shift"), 0.0f, 0.0f);
    for (size_t i = 0; i < f.reflectors.size(); ++i) {
      const std::string idx = fmt::format("[{}]", i);
      const Frame::Reflector& r = f.reflectors[i];
      gl.Uniform3f(gl.GetUniformLocation(program, ("u_reflector_point" + idx).c_str()), static_cast<float>(r.point_camera.x()),
                   static_cast<float>(r.point_camera.y()), static_cast<float>(r.point_camera.z()));
      gl.Uniform3f(gl.GetUniformLocation(program, ("u_reflector_normal" + idx).c_str()),
                   static_cast<float>(r.normal_camera.x()), static_cast<float>(r.normal_camera.y()),
                   static_cast<float>(r.normal_camera.z()));
      gl.Uniform1f(gl.GetUniformLocation(program, ("u_reflector_size" + idx).c_str()), static_cast<float>(r.size_m));
      gl.Uniform1i(gl.GetUniformLocation(program, ("u_reflector_square" + idx).c_str()), r.square ? 1 : 0);
      gl.Uniform1i(gl.GetUniformLocation(program, ("u_reflector_material" + idx).c_str()), r.material);
    }
    gl.Uniform1f(gl.GetUniformLocation(program, "u_image_height"), static_cast<float>(f.H));
    gl.Uniform1i(gl.GetUniformLocation(program, "u_prefilter"), f.analytic ? 1 : 0);
    for (size_t i = 0; i < f.lights.size(); ++i) {
      const std::string idx = fmt::format("[{}]", i);
      gl.Uniform1i(gl.GetUniformLocation(program, ("u_light_type" + idx).c_str()),
                   f.lights[i]->type == Light::Type::kArea ? 1 : 0);
      const Vec3 n = f.T_camera_base.linear() * f.lights[i]->direction_in_base.normalized();
      gl.Uniform3f(gl.GetUniformLocation(program, ("u_light_normal" + idx).c_str()), static_cast<float>(n.x()),
                   static_cast<float>(n.y()), static_cast<float>(n.z()));
      const double area = f.lights[i]->type == Light::Type::kArea ? f.lights[i]->width_m * f.lights[i]->height_m : 1.0;
      const Vec3 power = f.lights[i]->intensity * area * f.lights[i]->color_rgb;
      gl.Uniform3f(gl.GetUniformLocation(program, ("u_light_power" + idx).c_str()), static_cast<float>(power.x()),
                   static_cast<float>(power.y()), static_cast<float>(power.z()));
      SetMatrix(gl, program, ("u_light_vp" + idx).c_str(), f.light_vp[i]);
      // One pass: an area light is shaded from its centre, its specular lobe widened by its radius
      // (shaders.cc); supersampling moves the light's point from pass to pass instead.
      const Vec3 pc = f.T_camera_base * f.lights[i]->position_in_base;
      gl.Uniform3f(gl.GetUniformLocation(program, ("u_light_pos" + idx).c_str()), static_cast<float>(pc.x()),
                   static_cast<float>(pc.y()), static_cast<float>(pc.z()));
      const double radius_m =
          f.analytic && f.lights[i]->type == Light::Type::kArea ? std::sqrt(area / M_PI) : 0.0;
      gl.Uniform1f(gl.GetUniformLocation(program, ("u_light_radius" + idx).c_str()), static_cast<float>(radius_m));
      gl.Uniform1i(gl.GetUniformLocation(program, ("u_shadow" + idx).c_str()), static_cast<GLint>(i));
    }
  }
  for (size_t i = 0; i < kMaxLights; ++i) {
    gl.ActiveTexture(GL_TEXTURE0 + static_cast<GLenum>(i));
    gl.BindTexture(GL_TEXTURE_2D, g.shadow_depth[i]);
  }
}

// One pass with principal point (cx, cy): the meshed parts and each analytic cylinder. With exact coverage
// the cylinders blend over the meshes, so these come first; in point-sampled passes (depth-tested, nothing
// blended: the same image in either order, but for exact depth ties) the cylinders come first, so that the
// meshes' fragments behind them fail the early depth test and are not shaded.
void Renderer::DrawScene(const Frame& f, int m, double cx, double cy) {
  const GlFunctions& gl = context_->gl();
  Gl& g = *gl_;
  const Eigen::Matrix4f P = ProjectionFromK(f.k.fx, f.k.fy, cx, cy, f.W, f.H, kNear, f.far_m);
  gl.Enable(GL_DEPTH_TEST);
  gl.DepthFunc(GL_LESS);
  gl.Disable(GL_BLEND);
  gl.BindVertexArray(g.vao);
  const auto draw_meshes = [&] {
    if (f.band) {
      gl.UseProgram(g.mesh[m]);
      SetMatrix(gl, g.mesh[m], "u_projection", P);
      gl.DrawArrays(GL_TRIANGLES, f.band_mesh_first, f.band_mesh_count);
      return;
    }
    // Depth pre-pass (photoreal): the meshes' parts hide one another (a plate's far faces behind its near
    // ones, the joints, the floor): their depth first, without colour, then their shading where it is the
    // nearest (GL_LEQUAL: the same fragments, the same vertex shader), so that each pixel is shaded once,
    // not once per covering face. The shading pass draws the triangles in reverse order: of fragments at
    // the same depth (two parts' coplanar faces) the last drawn is kept, which is then the one that
    // GL_LESS in the original order keeps: the same image, bit for bit.
    // (In the point-sampled passes the cylinders come first and win their depth ties with the meshes,
    // which the pre-pass's GL_LEQUAL would give to the meshes: those passes go without it.)
    const bool pre_pass = options_.exact_shortcuts && m == 1 && f.analytic;
    if (pre_pass) {
      gl.UseProgram(g.mesh_depth);
      SetMatrix(gl, g.mesh_depth, "u_projection", P);
      gl.ColorMask(GL_FALSE, GL_FALSE, GL_FALSE, GL_FALSE);
      gl.DrawArrays(GL_TRIANGLES, 0, f.mesh.mesh_vertex_count);
      gl.ColorMask(GL_TRUE, GL_TRUE, GL_TRUE, GL_TRUE);
      gl.DepthFunc(GL_LEQUAL);
    }
    gl.UseProgram(g.mesh[m]);
    SetMatrix(gl, g.mesh[m], "u_projection", P);
    gl.DrawArrays(GL_TRIANGLES, pre_pass ? f.reversed_mesh_first : 0, f.mesh.mesh_vertex_count);
    gl.DepthFunc(GL_LESS);
  };
  const bool meshes_first = f.analytic || m == 2;  // (the depth and masks pass: as it always was)
  if (meshes_first) draw_meshes();
  const GLuint point_sampled = f.band ? g.cylinder_tiles[m] : g.cylinder[m];
  const GLuint exact = m < 2 ? g.cylinder_exact[m] : point_sampled;
  for (const GLuint program : {point_sampled, exact}) {
    gl.UseProgram(program);
    SetMatrix(gl, program, "u_projection", P);
    gl.Uniform4f(gl.GetUniformLocation(program, "u_intrinsics"), static_cast<float>(f.k.fx),
                 static_cast<float>(f.k.fy), static_cast<float>(cx), static_cast<float>(cy));
  }
  // One shader invocation per MSAA sample on the legs: each sample casts its own ray.
  gl.Enable(GL_SAMPLE_SHADING);
  gl.MinSampleShading(1.0f);
  gl.BlendFunc(GL_SRC_ALPHA, GL_ONE_MINUS_SRC_ALPHA);
  for (const size_t index : f.far_to_near) {
    const CylinderImpostor& c = f.mesh.cylinders[index];
    if (f.band && f.band_cylinders[index].second == 0) continue;  // its image touches no band tile
    // Exact coverage needs the silhouette lines: the truth's (scenes/leg_projection.h), with line 2
    // negated so that both are positive inside. Without them (the camera inside the cylinder, or an
    // end behind it) the cylinder is point-sampled.
    const std::optional<LegImage> image =
        f.analytic && m != 2 ? ProjectLeg(f.k, c.start_camera, c.u_camera, c.radius_m, 0.0, c.length_m) : std::nullopt;
    const GLuint cyl = image ? exact : point_sampled;
    gl.UseProgram(cyl);
    if (image) {
      gl.Enable(GL_BLEND);
      for (size_t i = 0; i < 2; ++i) {
        const Eigen::Vector3d l = (i == 0 ? 1.0 : -1.0) * image->lines_px[i];
        gl.Uniform3f(gl.GetUniformLocation(cyl, i == 0 ? "u_line1" : "u_line2"), static_cast<float>(l.x()),
                     static_cast<float>(l.y()), static_cast<float>(l.z()));
      }
    } else {
      gl.Disable(GL_BLEND);
    }
    gl.Uniform3f(gl.GetUniformLocation(cyl, "u_cyl_start"), static_cast<float>(c.start_camera.x()),
                 static_cast<float>(c.start_camera.y()), static_cast<float>(c.start_camera.z()));
    gl.Uniform3f(gl.GetUniformLocation(cyl, "u_cyl_axis"), static_cast<float>(c.u_camera.x()),
                 static_cast<float>(c.u_camera.y()), static_cast<float>(c.u_camera.z()));
    gl.Uniform1f(gl.GetUniformLocation(cyl, "u_cyl_length"), static_cast<float>(c.length_m));
    gl.Uniform1f(gl.GetUniformLocation(cyl, "u_cyl_radius"), static_cast<float>(c.radius_m));
    // Each pixel of a box's image is covered twice, by a near face and a far one, which cast the same
    // ray; the second is rejected by the depth test, but only after it ran (the shader writes its depth).
    // Culling GL_BACK keeps the far faces alone, the ones whose inner side faces the camera (the box is
    // wound that way): the same image at about 3/4 of the photoreal frame's time, and from a camera
    // inside the box (or near enough that the near plane cuts its near faces) every face still drawn.
    if (f.band) {  // the band's tile quads: each pixel once
      gl.Disable(GL_CULL_FACE);
      gl.DrawArrays(GL_TRIANGLES, f.band_cylinders[index].first, f.band_cylinders[index].second);
      continue;
    }
    if (options_.exact_shortcuts) {
      gl.Enable(GL_CULL_FACE);
      gl.CullFace(GL_BACK);
    } else {
      gl.Disable(GL_CULL_FACE);
    }
    gl.DrawArrays(GL_TRIANGLES, c.first_vertex, 36);
  }
  gl.Disable(GL_CULL_FACE);
  gl.Disable(GL_BLEND);
  gl.Disable(GL_SAMPLE_SHADING);
  if (!meshes_first) draw_meshes();
}

// The supersampling (or MSAA) passes, each added into the accumulation buffer with weight 1 / passes.
unsigned Renderer::AccumulatePasses(Frame& f, int samples) {
  const GlFunctions& gl = context_->gl();
  Gl& g = *gl_;
  const bool msaa = options_.msaa_samples > 1;
  const std::vector<Eigen::Vector2d> offsets =
      msaa ? MsaaPassOffsets(samples / options_.msaa_samples, options_.msaa_samples) : SupersamplingOffsets(samples);
  // One point-sampled pass (exact coverage included) is read from the pass target itself: accumulating
  // it with weight 1 would only copy it (0 + 1 x v = v in float).
  const bool single = !msaa && offsets.size() == 1;
  if (f.band) {
    f.band_sum.assign(static_cast<size_t>(f.band_box[2]) * static_cast<size_t>(f.band_box[3]), 0.0f);
  } else if (!single) {
    gl.BindFramebuffer(GL_FRAMEBUFFER, g.accum_fbo);
    gl.Viewport(0, 0, f.W, f.H);
    gl.ClearColor(0, 0, 0, 0);
    gl.Clear(GL_COLOR_BUFFER_BIT);
  }
  const float weight = 1.0f / static_cast<float>(offsets.size());
  std::vector<float> pass;  // the band's passes, one at a time
  for (size_t s = 0; s < offsets.size(); ++s) {
    gl.BindFramebuffer(GL_FRAMEBUFFER, msaa ? g.ms_fbo : g.pass_fbo);
    gl.Viewport(0, 0, f.W, f.H);
    gl.ClearColor(f.background, f.background, f.background, 1.0f);
    // The edge band's passes: depth 0 but in the band (1 there, written over the band's tiles), so that the
    // meshes' fragments outside it fail the depth test before they are shaded.
    gl.ClearDepth(f.band ? 0.0 : 1.0);
    gl.Clear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
    gl.ClearDepth(1.0);  // what every other clear (the shadow maps', the next frame's) expects
    if (f.band) {
      gl.Enable(GL_DEPTH_TEST);
      gl.DepthFunc(GL_ALWAYS);
      gl.UseProgram(g.band_depth);
      gl.BindVertexArray(g.vao);
      gl.ColorMask(GL_FALSE, GL_FALSE, GL_FALSE, GL_FALSE);  // depth alone: the band keeps the background
      gl.DrawArrays(GL_TRIANGLES, f.band_tiles_first, f.band_tiles_count);
      gl.ColorMask(GL_TRUE, GL_TRUE, GL_TRUE, GL_TRUE);
    }
    if (!f.flat && !f.analytic) {
      // Supersampling: this pass's point on each area light (stratified like the pixel samples).
      for (const GLuint program : {g.mesh[f.mode], g.cylinder[f.mode], g.cylinder_exact[f.mode], g.cylinder_tiles[f.mode]}) {
        gl.UseProgram(program);
        for (size_t i = 0; i < f.lights.size(); ++i) {
          Vec3 p = f.lights[i]->position_in_base;
          if (f.lights[i]->type == Light::Type::kArea) {
            const Vec3 n = f.lights[i]->direction_in_base.normalized();
            const Vec3 e1 = n.unitOrthogonal(), e2 = n.cross(e1);
            const Eigen::Vector2d xi = offsets[(s * 7 + 3) % offsets.size()];
            p += xi.x() * f.lights[i]->width_m * e1 + xi.y() * f.lights[i]->height_m * e2;
          }
          const Vec3 pc = f.T_camera_base * p;
          gl.Uniform3f(gl.GetUniformLocation(program, fmt::format("u_light_pos[{}]", i).c_str()),
                       static_cast<float>(pc.x()), static_cast<float>(pc.y()), static_cast<float>(pc.z()));
        }
        // Reflections: this pass's rotation of the lobe's directions (the R2 sequence).
        const auto r2 = [s](double alpha) { return static_cast<float>(std::fmod(s * alpha, 1.0)); };
        gl.Uniform2f(gl.GetUniformLocation(program, "u_env_shift"), r2(0.7548776662), r2(0.5698402910));
      }
    }
    // Shift the principal point by -s: pixel i then samples the image at i + s.
    DrawScene(f, f.mode, f.k.cx - offsets[s].x(), f.k.cy - offsets[s].y());
    if (msaa) {  // resolve: the mean of the pass's samples
      gl.BindFramebuffer(GL_READ_FRAMEBUFFER, g.ms_fbo);
      gl.BindFramebuffer(GL_DRAW_FRAMEBUFFER, g.pass_fbo);
      gl.BlitFramebuffer(0, 0, f.W, f.H, 0, 0, f.W, f.H, GL_COLOR_BUFFER_BIT, GL_NEAREST);
    }
    if (single) break;
    if (f.band) {
      // The band's passes are summed here, over their box: the same float operations as the blending
      // below (weight x value, then added: the same floats, bit for bit), without drawing the band's many
      // small quads once more.
      pass.resize(f.band_sum.size());
      gl.BindFramebuffer(GL_FRAMEBUFFER, g.pass_fbo);
      gl.ReadBuffer(GL_COLOR_ATTACHMENT0);
      gl.PixelStorei(GL_PACK_ALIGNMENT, 1);
      gl.ReadPixels(f.band_box[0], f.band_box[1], f.band_box[2], f.band_box[3], GL_RED, GL_FLOAT, pass.data());
      for (size_t i = 0; i < pass.size(); ++i) f.band_sum[i] += weight * pass[i];
      continue;
    }
    // Add this pass into the accumulation buffer.
    gl.BindFramebuffer(GL_FRAMEBUFFER, g.accum_fbo);
    gl.Disable(GL_DEPTH_TEST);
    gl.Enable(GL_BLEND);
    gl.BlendFunc(GL_ONE, GL_ONE);
    gl.UseProgram(g.accumulate);
    gl.ActiveTexture(GL_TEXTURE0 + kMaxLights);
    gl.BindTexture(GL_TEXTURE_2D, g.pass_color);
    gl.Uniform1i(gl.GetUniformLocation(g.accumulate, "u_pass"), kMaxLights);
    gl.Uniform1f(gl.GetUniformLocation(g.accumulate, "u_weight"), weight);
    gl.BindVertexArray(g.empty_vao);
    gl.DrawArrays(GL_TRIANGLES, 0, 3);
  }
  gl.Disable(GL_BLEND);
  return single ? g.pass_fbo : g.accum_fbo;
}

// What the edge band's passes draw, in the frame's vertex buffer in place of its meshes. A pixel's value depends only on
// the fragments drawn at it, and only band pixels are kept, so geometry that reaches no band tile can go:
// - the meshed triangles whose image's bounding box (grown by 1 px, the passes' sub-pixel shifts) touches
//   no band tile are left out (the others keep their order), sparing their vertex work in every pass;
// - each cylinder is drawn over the band tiles that its image touches (the convex hull of its end circles'
//   images, grown by the sampling's sagitta and 1.5 px for the shifts), as window-space quads, instead of
//   over its box: its shader casts the pixel's ray from gl_FragCoord, so it gives the same fragments, and
//   the box's pixels away from the band are not shaded. A cylinder with a point at or behind the near
//   plane (no bounded image) is drawn over every band tile.
void Renderer::BandGeometry(Frame& f, const std::vector<std::uint8_t>& tiles, int TW, int TH) {
  const GlFunctions& gl = context_->gl();
  Gl& g = *gl_;
  const int W = f.W, H = f.H;
  // Summed-area table of the tiles: any band tile in a window-space rectangle in O(1).
  std::vector<int> sat(static_cast<size_t>(TW + 1) * static_cast<size_t>(TH + 1), 0);
  const auto at = [TW](int tx, int ty) { return static_cast<size_t>(ty) * static_cast<size_t>(TW + 1) + static_cast<size_t>(tx); };
  for (int ty = 0; ty < TH; ++ty)
    for (int tx = 0; tx < TW; ++tx)
      sat[at(tx + 1, ty + 1)] = tiles[static_cast<size_t>(ty) * static_cast<size_t>(TW) + static_cast<size_t>(tx)] +
                                sat[at(tx, ty + 1)] + sat[at(tx + 1, ty)] - sat[at(tx, ty)];
  // The tile (clamped to the grid) of window coordinate x, in a grid of n tiles.
  const auto tile_of = [](double x, int n) { return std::clamp(static_cast<int>(std::floor(x / kBandTile)), 0, n - 1); };
  const auto any_tile = [&](double x0, double y0, double x1, double y1) {  // window coordinates (px)
    if (x1 < 0.0 || y1 < 0.0 || x0 > W || y0 > H) return false;
    const int tx0 = tile_of(x0, TW), tx1 = tile_of(x1, TW), ty0 = tile_of(y0, TH), ty1 = tile_of(y1, TH);
    return sat[at(tx1 + 1, ty1 + 1)] - sat[at(tx0, ty1 + 1)] - sat[at(tx1 + 1, ty0)] + sat[at(tx0, ty0)] > 0;
  };
  // A camera-frame point's window position: u = fx x / z + cx is the image column (centres at integers),
  // the window's x is u + 1/2 and its y (rows from the bottom) H - v - 1/2.
  const auto window = [&f, H](const Vec3& p, Vec2* w) {
    if (!(p.z() > kNear)) return false;
    *w = Vec2(f.k.fx * p.x() / p.z() + f.k.cx + 0.5, H - (f.k.fy * p.y() / p.z() + f.k.cy) - 0.5);
    return true;
  };
  // The band passes draw nothing else, and the frame's other passes are done: the buffer holds these alone.
  std::vector<MeshVertex> vertices;
  f.band_mesh_first = 0;
  for (int t = 0; t + 2 < f.mesh.mesh_vertex_count; t += 3) {
    Vec2 w[3];
    bool keep = false, bounded = true;
    for (int i = 0; i < 3; ++i) {
      const float* p = f.mesh.vertices[static_cast<size_t>(t + i)].p_camera;
      bounded = bounded && window(Vec3(p[0], p[1], p[2]), &w[i]);
    }
    if (!bounded) {
      keep = true;
    } else {
      const Vec2 lo = w[0].cwiseMin(w[1]).cwiseMin(w[2]), hi = w[0].cwiseMax(w[1]).cwiseMax(w[2]);
      keep = any_tile(lo.x() - 1.0, lo.y() - 1.0, hi.x() + 1.0, hi.y() + 1.0);
    }
    if (keep)
      for (int i = 0; i < 3; ++i) vertices.push_back(f.mesh.vertices[static_cast<size_t>(t + i)]);
  }
  f.band_mesh_count = static_cast<int>(vertices.size()) - f.band_mesh_first;
  const auto band_tile = [&tiles, TW](int tx, int ty) {
    return tiles[static_cast<size_t>(ty) * static_cast<size_t>(TW) + static_cast<size_t>(tx)] != 0;
  };
  f.band_tiles_first = static_cast<int>(vertices.size());
  AppendTileRuns(W, H, 0, TW - 1, 0, TH - 1, 0, 0, band_tile, &vertices);
  f.band_tiles_count = static_cast<int>(vertices.size()) - f.band_tiles_first;
  f.band_cylinders.assign(f.mesh.cylinders.size(), {0, 0});
  for (size_t ci = 0; ci < f.mesh.cylinders.size(); ++ci) {
    const CylinderImpostor& c = f.mesh.cylinders[ci];
    // The cylinder's image is the convex hull of its two end circles' images: sampled at kRim points each,
    // the hull of the samples lies inside it by at most the sagitta r_px (1 - cos(pi / kRim)).
    constexpr int kRim = 32;
    std::vector<cv::Point2f> corners, hull;
    bool bounded = true;
    Vec2 lo = Vec2::Constant(1e300), hi = Vec2::Constant(-1e300);
    const Vec3 e1 = c.u_camera.unitOrthogonal(), e2 = c.u_camera.cross(e1);
    double z_min = 1e300;
    for (int i = 0; i < 2 * kRim && bounded; ++i) {
      const double a = 2.0 * M_PI * (i % kRim) / kRim;
      const Vec3 p = c.start_camera + (i < kRim ? 0.0 : c.length_m) * c.u_camera +
                     c.radius_m * (std::cos(a) * e1 + std::sin(a) * e2);
      Vec2 w;
      bounded = window(p, &w);
      z_min = std::min(z_min, p.z());
      lo = lo.cwiseMin(w), hi = hi.cwiseMax(w);
      corners.emplace_back(static_cast<float>(w.x()), static_cast<float>(w.y()));
    }
    const double sagitta_px = bounded ? c.radius_m * std::max(f.k.fx, f.k.fy) / z_min * (1.0 - std::cos(M_PI / kRim)) : 0.0;
    const double reach = std::sqrt(0.5) * kBandTile + 1.5 + sagitta_px;  // a tile's half diagonal, shifts, rounding
    int tx0 = 0, tx1 = TW - 1, ty0 = 0, ty1 = TH - 1;
    if (bounded) {
      cv::convexHull(corners, hull);
      const double m = 1.5 + sagitta_px;
      tx0 = tile_of(lo.x() - m, TW), ty0 = tile_of(lo.y() - m, TH);
      tx1 = tile_of(hi.x() + m, TW), ty1 = tile_of(hi.y() + m, TH);
      if (hi.x() + m < 0.0 || hi.y() + m < 0.0 || lo.x() - m > W || lo.y() - m > H) tx1 = tx0 - 1;  // off screen
    }
    const int first = static_cast<int>(vertices.size());
    AppendTileRuns(W, H, tx0, tx1, ty0, ty1, c.material, c.leg, [&](int tx, int ty) {
      if (!band_tile(tx, ty)) return false;
      const cv::Point2f centre((tx + 0.5f) * kBandTile, (ty + 0.5f) * kBandTile);
      return !bounded || cv::pointPolygonTest(hull, centre, true) >= -reach;
    }, &vertices);
    f.band_cylinders[ci] = {first, static_cast<int>(vertices.size()) - first};
  }
  gl.BindVertexArray(g.vao);
  gl.BindBuffer(GL_ARRAY_BUFFER, g.vbo);
  gl.BufferData(GL_ARRAY_BUFFER, static_cast<GLsizeiptr>(vertices.size() * sizeof(MeshVertex)), vertices.data(),
                GL_STREAM_DRAW);
}

// Supersampling near the outlines (edge_samples): the band of pixels whose centre lies within edge_band_px
// of a cylinder's outline segment, drawn again in edge_samples point-sampled passes, their mean replacing
// the one pass's value there. The passes are scissored to the band's bounding box, and depth 0 outside the
// band rejects the meshes' fragments there before they are shaded (llvmpipe's early depth test; a discard
// in the shader would not spare the shading). The cylinders' fragments, whose shader writes its depth, are
// tested after it: they are drawn over the band's tiles alone (BandGeometry).
void Renderer::EdgeBandPasses(Frame& f, RenderedImage* out) {
  const GlFunctions& gl = context_->gl();
  Gl& g = *gl_;
  const int W = f.W, H = f.H;
  const double band = options_.edge_band_px;
  std::vector<std::uint8_t> mask(static_cast<size_t>(W) * static_cast<size_t>(H), 0);  // GL rows: bottom first
  bool any = false;
  int box[4] = {W, H, -1, -1};  // the band's bounding box (u0, v0, u1, v1): the passes are scissored to it
  // Tiles of kBandTile^2 px (GL rows) holding a band pixel: what the band's passes draw the cylinders over.
  const int TW = (W + kBandTile - 1) / kBandTile, TH = (H + kBandTile - 1) / kBandTile;
  std::vector<std::uint8_t> tiles(static_cast<size_t>(TW) * static_cast<size_t>(TH), 0);
  for (const CylinderImpostor& c : f.mesh.cylinders) {
    const std::optional<LegImage> image = ProjectLeg(f.k, c.start_camera, c.u_camera, c.radius_m, 0.0, c.length_m);
    if (!image) continue;
    for (const auto& segment : image->segments_px) {
      const Vec2 a = segment[0], d = segment[1] - segment[0];
      const double d2 = std::max(d.squaredNorm(), 1e-12);
      const int u0 = std::max(0, static_cast<int>(std::floor(std::min(a.x(), a.x() + d.x()) - band)));
      const int u1 = std::min(W - 1, static_cast<int>(std::ceil(std::max(a.x(), a.x() + d.x()) + band)));
      const int v0 = std::max(0, static_cast<int>(std::floor(std::min(a.y(), a.y() + d.y()) - band)));
      const int v1 = std::min(H - 1, static_cast<int>(std::ceil(std::max(a.y(), a.y() + d.y()) + band)));
      for (int v = v0; v <= v1; ++v)
        for (int u = u0; u <= u1; ++u) {
          const Vec2 p(u, v);
          const double t = std::clamp((p - a).dot(d) / d2, 0.0, 1.0);
          if ((p - a - t * d).squaredNorm() <= band * band) {
            mask[static_cast<size_t>(H - 1 - v) * static_cast<size_t>(W) + static_cast<size_t>(u)] = 255;
            tiles[static_cast<size_t>((H - 1 - v) / kBandTile) * static_cast<size_t>(TW) + static_cast<size_t>(u / kBandTile)] = 1;
            any = true;
            box[0] = std::min(box[0], u), box[1] = std::min(box[1], v);
            box[2] = std::max(box[2], u), box[3] = std::max(box[3], v);
          }
        }
    }
  }
  if (!any) return;
  BandGeometry(f, tiles, TW, TH);
  gl.ActiveTexture(GL_TEXTURE0 + kMaxLights + 1);
  gl.BindTexture(GL_TEXTURE_2D, g.band);
  gl.PixelStorei(GL_UNPACK_ALIGNMENT, 1);
  gl.TexImage2D(GL_TEXTURE_2D, 0, GL_R8, W, H, 0, GL_RED, GL_UNSIGNED_BYTE, mask.data());
  f.analytic = false;
  f.band = true;
  SetSharedUniforms(f);
  gl.Enable(GL_SCISSOR_TEST);
  const int bw = box[2] - box[0] + 1, bh = box[3] - box[1] + 1, gl_row0 = H - 1 - box[3];
  f.band_box[0] = box[0], f.band_box[1] = gl_row0, f.band_box[2] = bw, f.band_box[3] = bh;
  gl.Scissor(box[0], gl_row0, bw, bh);  // GL rows count from the bottom
  AccumulatePasses(f, options_.edge_samples);
  gl.Disable(GL_SCISSOR_TEST);
  f.analytic = true;
  f.band = false;
  // Only the scissored box was drawn: put its band pixels into the image.
  const std::vector<float>& buffer = f.band_sum;
  const size_t row = static_cast<size_t>(W);
  for (int r = 0; r < bh; ++r) {  // GL row gl_row0 + r is the image's row H - 1 - (gl_row0 + r)
    const size_t gl_r = static_cast<size_t>(gl_row0 + r), v = static_cast<size_t>(H - 1 - (gl_row0 + r));
    for (int c = 0; c < bw; ++c) {
      const size_t u = static_cast<size_t>(box[0] + c);
      const size_t b = static_cast<size_t>(r) * static_cast<size_t>(bw) + static_cast<size_t>(c);
      if (mask[gl_r * row + u]) out->value[v * row + u] = buffer[b];
    }
  }
}

// The accumulated image, and depth and masks when asked for, rows flipped so that v points down.
RenderedImage Renderer::ReadBack(const Frame& f, unsigned image_fbo) {
  const GlFunctions& gl = context_->gl();
  Gl& g = *gl_;
  const int W = f.W, H = f.H;
  RenderedImage out;
  out.width = W;
  out.height = H;
  const size_t row = static_cast<size_t>(W), pixels = row * static_cast<size_t>(H);
  // Not value-initialised: ReadPixels fills every element.
  const std::unique_ptr<float[]> buffer(new float[pixels * (options_.depth || options_.masks ? 4 : 1)]);
  gl.BindFramebuffer(GL_FRAMEBUFFER, image_fbo);
  gl.ReadBuffer(GL_COLOR_ATTACHMENT0);
  gl.PixelStorei(GL_PACK_ALIGNMENT, 1);
  gl.ReadPixels(0, 0, W, H, GL_RED, GL_FLOAT, buffer.get());
  out.value.resize(pixels);
  for (int r = 0; r < H; ++r)  // GL's row 0 is the bottom one: flip so that v points down
    std::memcpy(out.value.data() + static_cast<size_t>(r) * row, buffer.get() + static_cast<size_t>(H - 1 - r) * row,
                row * sizeof(float));

  if (options_.depth || options_.masks) {
    gl.BindFramebuffer(GL_FRAMEBUFFER, g.info_fbo);
    gl.Viewport(0, 0, W, H);
    gl.ClearColor(0, 0, 0, 0);
    gl.Clear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
    DrawScene(f, 2, f.k.cx, f.k.cy);
    gl.ReadPixels(0, 0, W, H, GL_RGBA, GL_FLOAT, buffer.get());
    if (options_.depth) out.depth_m.resize(pixels);
    if (options_.masks) out.mask.resize(pixels);
    if (options_.masks) out.material.assign(pixels, static_cast<std::uint8_t>(kBackground));
    for (int r = 0; r < H; ++r) {
      for (int c = 0; c < W; ++c) {
        const float* px = buffer.get() + (static_cast<size_t>(H - 1 - r) * row + static_cast<size_t>(c)) * 4;
        const size_t i = static_cast<size_t>(r) * row + static_cast<size_t>(c);
        if (options_.depth) out.depth_m[i] = px[0];
        if (options_.masks) {
          out.mask[i] = static_cast<std::uint8_t>(px[1] + 0.5f);
          if (px[3] > 0.5f) out.material[i] = static_cast<std::uint8_t>(px[2] + 0.5f);
        }
      }
    }
  }
  return out;
}

}  // namespace sgcal
