#include "render/shaders.h"

namespace sgcal::shaders {

const char* const kSceneVertex = R"(#version 450 core
layout(location = 0) in vec3 a_p_camera;
layout(location = 1) in vec3 a_n_camera;
layout(location = 2) in vec3 a_p_base;
layout(location = 3) in vec2 a_tex;
layout(location = 4) in int a_material;
layout(location = 5) in int a_leg;
uniform mat4 u_projection;
out vec3 v_p_camera;
out vec3 v_n_camera;
out vec3 v_p_base;
out vec2 v_tex;
flat out int v_material;
flat out int v_leg;
void main() {
  v_p_camera = a_p_camera;
  v_n_camera = a_n_camera;
  v_p_base = a_p_base;
  v_tex = a_tex;
  v_material = a_material;
  v_leg = a_leg;
  gl_Position = u_projection * vec4(a_p_camera, 1.0);
}
)";

const char* const kFragmentCommon = R"(
// SGCAL_MODE (defined before this text): 0 flat (constant value per part),
// 1 photoreal (luminance of the linear RGB radiance: the sensor is
// monochrome), 2 info (camera z, leg, material).
uniform float u_flat_value[7];
uniform vec3 u_base_color[7];
uniform float u_metallic[7];
uniform float u_roughness[7];
uniform int u_texture[7];          // 0 none, 1 brushed, 2 checker, 3 noise
uniform int u_num_lights;
uniform int u_light_type[4];       // 0 point, 1 area
uniform vec3 u_light_pos[4];       // camera frame (this pass's sample on an area light)
uniform vec3 u_light_normal[4];    // camera frame, area lights
uniform vec3 u_light_power[4];     // colour x intensity (x area for area lights)
uniform float u_light_radius[4];   // area lights: radius of the disc of the same area (m), 0 for points
uniform int u_prefilter;           // 1: textures averaged over the pixel's footprint (one pass), 0: point-sampled
uniform mat4 u_light_vp[4];        // base frame -> light clip
uniform sampler2DShadow u_shadow[4];
uniform vec3 u_env_radiance;
uniform mat3 u_R_base_camera;
uniform vec3 u_t_base_camera;      // base-frame position of the camera centre
uniform int u_env_samples;         // the GGX lobe's directions in this pass (reflections)
uniform vec2 u_env_shift;          // this pass's rotation of their Hammersley set (0 in the one pass)
uniform int u_num_reflectors;      // the floor and the plates' faces, seen in mirror directions
uniform vec3 u_reflector_point[3];   // camera frame: the face's centre
uniform vec3 u_reflector_normal[3];  // camera frame, unit, outward (towards what sees it)
uniform float u_reflector_size[3];   // disc radius (m), or the square's half side
uniform int u_reflector_square[3];   // 1: a square with sides along base x and y (the floor)
uniform int u_reflector_material[3];
layout(location = 0) out vec4 o_out;

const float PI = 3.14159265358979;

uint Hash(uint x) {
  x ^= x >> 16; x *= 0x7feb352du; x ^= x >> 15; x *= 0x846ca68bu; x ^= x >> 16;
  return x;
}
float Hash01(ivec2 c) { return float(Hash(uint(c.x) * 1973u + Hash(uint(c.y) + 9277u))) / 4294967295.0; }
float ValueNoise(vec2 p) {
  ivec2 i = ivec2(floor(p));
  vec2 f = fract(p);
  f = f * f * (3.0 - 2.0 * f);
  return mix(mix(Hash01(i), Hash01(i + ivec2(1, 0)), f.x), mix(Hash01(i + ivec2(0, 1)), Hash01(i + ivec2(1, 1)), f.x), f.y);
}

float Shadow(int i, vec3 p_base) {
  vec4 c = u_light_vp[i] * vec4(p_base, 1.0);
  vec3 uvz = (c.xyz / c.w) * 0.5 + 0.5;
  if (c.w <= 0.0 || any(lessThan(uvz.xy, vec2(0.0))) || any(greaterThan(uvz.xy, vec2(1.0)))) return 1.0;
  return texture(u_shadow[i], vec3(uvz.xy, uvz.z - 0.0005));  // 2x2 percentage-closer filter
}

// The split sum's environment BRDF F0 A + B: Schlick's Fresnel integrated over the GGX lobe (Karis
// 2014's analytic fit in roughness and n.v).
vec3 EnvBrdf(vec3 F0, float rough, float nv) {
  vec4 r4 = rough * vec4(-1.0, -0.0275, -0.572, 0.022) + vec4(1.0, 0.0425, 1.04, -0.04);
  float a004 = min(r4.x * r4.x, exp2(-9.28 * nv)) * r4.x + r4.y;
  vec2 AB = vec2(-1.04, 1.04) * a004 + r4.zw;
  return F0 * AB.x + AB.y;
}

// Burley's (Disney) diffuse lobe over Lambert's, as Cycles' Principled BSDF: its retro-reflection
// brightens rough surfaces seen or lit at grazing angles; fd90 = 0.5 + 2 roughness (l.h)^2.
float Burley(float fd90, float nl, float nv) {
  float fl = 1.0 - nl, fv = 1.0 - nv;
  return (1.0 + (fd90 - 1.0) * fl * fl * fl * fl * fl) * (1.0 + (fd90 - 1.0) * fv * fv * fv * fv * fv);
}

// Burley's lobe averaged over the sky's directions, seen along n.v: with l = n, (l.h)^2 = (1 + n.v) / 2,
// and the n.l-weighted mean of (1 - n.l)^5 is 1/21.
float BurleySky(float rough, float nv) {
  float fd90 = 0.5 + rough * (1.0 + nv), fv = 1.0 - nv;
  return (1.0 + (fd90 - 1.0) / 21.0) * (1.0 + (fd90 - 1.0) * fv * fv * fv * fv * fv);
}

vec3 Sky(vec3 d_camera) {
  return u_env_radiance * (0.35 + 0.65 * clamp(0.5 + 0.5 * (u_R_base_camera * d_camera).z, 0.0, 1.0));
}

// The sky's irradiance over pi on a surface of normal n (camera frame), the lower half of the sky
// included: for radiance c (a + b z), a = 0.675, b = 0.325, it is c (a + 2 b n_z / 3).
vec3 SkyIrradiance(vec3 n_camera) {
  return u_env_radiance * (0.675 + 0.21666667 * (u_R_base_camera * n_camera).z);
}

// The radiance arriving at p (camera frame) from direction d: the nearest reflector that the ray meets
// (its diffuse radiance, lit by the lights through their shadow maps and by the sky, textures at
// their mean), else the sky.
vec3 Incoming(vec3 p, vec3 d) {
  float best = 1e30;
  int hit = -1;
  vec3 h_best = vec3(0.0);
  for (int i = 0; i < 3; ++i) {
    if (i >= u_num_reflectors) break;
    float den = dot(u_reflector_normal[i], d);
    if (den >= -1e-6) continue;
    float t = dot(u_reflector_point[i] - p, u_reflector_normal[i]) / den;
    if (t <= 1e-6 || t >= best) continue;
    vec3 h = p + t * d;
    vec3 e = u_R_base_camera * (h - u_reflector_point[i]);
    bool inside = u_reflector_square[i] != 0 ? max(abs(e.x), abs(e.y)) <= u_reflector_size[i]
                                             : dot(e, e) <= u_reflector_size[i] * u_reflector_size[i];
    if (!inside) continue;
    best = t;
    hit = i;
    h_best = h;
  }
  if (hit < 0) return Sky(d);
  int m = u_reflector_material[hit];
  vec3 n = u_reflector_normal[hit];
  vec3 h_base = u_R_base_camera * h_best + u_t_base_camera;
  vec3 e = vec3(0.0);
  for (int i = 0; i < 4; ++i) {
    if (i >= u_num_lights) break;
    vec3 Ld = u_light_pos[i] - h_best;
    float d2 = dot(Ld, Ld);
    float nl = dot(n, Ld) / sqrt(d2);
    if (nl <= 0.0) continue;
    vec3 power = u_light_power[i] / d2;
    if (u_light_type[i] == 1) power *= max(dot(u_light_normal[i], -Ld / sqrt(d2)), 0.0);
    e += power * nl * Shadow(i, h_base) / PI;
  }
  e += SkyIrradiance(n);
  float nv = clamp(-dot(n, d), 0.0, 1.0);  // towards the ray's origin; the lights' side averaged as the sky's
  e *= BurleySky(u_roughness[m], nv);
  return e * u_base_color[m] * (1.0 - u_metallic[m]) + Sky(reflect(d, n)) * EnvBrdf(mix(vec3(0.04), u_base_color[m], u_metallic[m]), u_roughness[m], nv);
}

// `footprint` is the pixel's extent in texture units: x in streaks of the
// brushed texture, y and z in checker squares along base x and y (textures
// are averaged over it, so that one sample per pixel does not alias them).
vec3 Radiance(vec3 p_camera, vec3 n_camera, vec3 p_base, vec2 tex_coord, int material, int leg, vec3 footprint) {
  vec3 albedo = u_base_color[material];
  float metallic = u_metallic[material];
  float rough = u_roughness[material];
  int tex = u_texture[material];
  if (tex == 1) {         // brushed: fine streaks along the part's axis, averaged over the pixel's footprint
    float y = tex_coord.y * 900.0;
    float w = u_prefilter != 0 ? clamp(footprint.x, 0.0, 1e3) : 0.0;
    float s = 0.0;
    if (w <= 1.0) {
      s = Hash01(ivec2(int(floor(y)), leg)) - 0.5;
    } else {  // the mean of the streaks under the footprint (16 of them at most, then a scaled draw)
      int n = int(min(ceil(w), 16.0));
      for (int k = 0; k < n; ++k) s += Hash01(ivec2(int(floor(y - 0.5 * w + (float(k) + 0.5) * w / float(n))), leg)) - 0.5;
      s /= float(n);
      if (w > 16.0) s *= sqrt(16.0 / w);
    }
    albedo *= 1.0 + 0.06 * s;
    rough = clamp(rough + 0.08 * s, 0.02, 1.0);
  } else if (tex == 2) {  // checker: 50 mm squares
    if (u_prefilter == 0) {
      ivec2 c = ivec2(floor(p_base.xy / 0.05));
      albedo *= ((c.x + c.y) & 1) == 0 ? 1.15 : 0.85;
    } else {  // box-filtered over the footprint: the square wave (+1 on even squares) integrates to a
              // triangle wave T, and its mean over the footprint is a difference of T
      vec2 c = p_base.xy / 0.05;
      vec2 w = clamp(footprint.yz, vec2(1e-4), vec2(1e3));
      vec2 sq = 2.0 * (abs(fract((c - 0.5 * w) * 0.5) - 0.5) - abs(fract((c + 0.5 * w) * 0.5) - 0.5)) / w;
      albedo *= 1.0 + 0.15 * clamp(sq.x * sq.y, -1.0, 1.0);
    }
  } else if (tex == 3) {  // noise: speckled paint
    albedo *= 0.9 + 0.2 * ValueNoise(p_base.xy * 400.0);
  }
  vec3 N = normalize(n_camera);
  vec3 V = normalize(-p_camera);
  if (dot(N, V) < 0.0) N = -N;
  float nv = max(dot(N, V), 1e-4);
  vec3 F0 = mix(vec3(0.04), albedo, metallic);
  float a = max(rough * rough, 1e-3);
  float a2 = a * a;
  float k = (rough + 1.0) * (rough + 1.0) / 8.0;
  vec3 color = vec3(0.0);
  for (int i = 0; i < 4; ++i) {
    if (i >= u_num_lights) break;
    vec3 Ld = u_light_pos[i] - p_camera;
    float d2 = dot(Ld, Ld);
    vec3 L = Ld / sqrt(d2);
    float nl = dot(N, L);
    if (nl <= 0.0) continue;
    vec3 power = u_light_power[i] / d2;
    if (u_light_type[i] == 1) power *= max(dot(u_light_normal[i], -L), 0.0);
    vec3 H = normalize(L + V);
    float nh = max(dot(N, H), 0.0);
    // An area light is shaded from its centre, its specular lobe widened by its
    // angular radius (Karis 2013: alpha' = alpha + r / 2d); D stays normalised.
    float al = min(a + u_light_radius[i] / (2.0 * sqrt(d2)), 1.0);
    float al2 = al * al;
    float den = nh * nh * (al2 - 1.0) + 1.0;
    float D = al2 / (PI * den * den);
    float G = (nv / (nv * (1.0 - k) + k)) * (nl / (nl * (1.0 - k) + k));
    float f1 = 1.0 - max(dot(V, H), 0.0);
    float f2 = f1 * f1;
    vec3 F = F0 + (1.0 - F0) * (f2 * f2 * f1);
    vec3 spec = D * G * F / (4.0 * nv * nl);
    vec3 kd = (1.0 - F) * (1.0 - metallic);
#if SGCAL_REFLECTIONS  // diffuse through Burley's lobe
    float lh = max(dot(L, H), 0.0);
    kd *= Burley(0.5 + 2.0 * rough * lh * lh, nl, nv);
#endif
    color += (kd * albedo / PI + spec) * power * nl * Shadow(i, p_base);
  }
  // Environment: the sky's radiance 0.35 + 0.65 (0.5 + 0.5 z), z up in the base frame. Without
  // SGCAL_REFLECTIONS (the default), the sky at the normal times albedo (1 - metallic) + F0 (1 -
  // roughness / 2), whatever the view. With it (RenderOptions::reflections), as a path tracer sees
  // it: diffuse, the sky's irradiance through Burley's lobe; specular (split sum, Karis 2013), the
  // mean radiance that the GGX lobe's mirror directions see (the nearest reflector, else the sky)
  // times the environment BRDF F0 A + B, Schlick's Fresnel integrated over the lobe (Karis 2014's
  // analytic fit of A, B in roughness and n.v). So a metal leg mirrors the floor, the plates and the
  // low sky, and brightens towards grazing. A compile-time switch, not a uniform: llvmpipe runs both
  // sides of a branch, so the lobe's loop ran, masked, in every default image (render 1.5x as long).
#if !SGCAL_REFLECTIONS
  color += Sky(N) * (albedo * (1.0 - metallic) + F0 * (1.0 - 0.5 * rough));
  return color;
#else
  color += SkyIrradiance(N) * albedo * (1.0 - metallic) * BurleySky(rough, nv);
  // The lobe's mean incoming radiance: u_env_samples GGX-distributed half vectors about N (a Hammersley
  // set, rotated by u_env_shift from pass to pass: 8 in the one pass, 2 per supersampling pass, whose
  // mean then holds 2 N of them; deterministic), their mirror directions weighted by n.l (the split
  // sum's prefiltered environment); dielectrics (F0 = 0.04) take the mirror direction alone.
  vec3 T1 = normalize(abs(N.z) < 0.9 ? cross(N, vec3(0.0, 0.0, 1.0)) : cross(N, vec3(1.0, 0.0, 0.0)));
  vec3 T2 = cross(N, T1);
  vec3 lobe = vec3(0.0);
  float lobe_w = 0.0;
  int n_env = metallic >= 0.5 ? u_env_samples : 1;  // dielectrics: F0 = 0.04, one direction suffices
  for (int s = 0; s < n_env; ++s) {
    float u1 = n_env == 1 ? 0.0 : fract((float(s) + 0.5) / float(n_env) + u_env_shift.x);
    float u2 = fract(float(bitfieldReverse(uint(s))) * 2.3283064365386963e-10 + u_env_shift.y);
    float ct = sqrt((1.0 - u1) / (1.0 + (a2 - 1.0) * u1));
    float st = sqrt(max(1.0 - ct * ct, 0.0));
    float ph = 2.0 * PI * u2;
    vec3 Hs = st * cos(ph) * T1 + st * sin(ph) * T2 + ct * N;
    vec3 Ls = reflect(-V, Hs);
    float w = dot(N, Ls);
    if (w <= 0.0) continue;
    lobe += Incoming(p_camera, Ls) * w;
    lobe_w += w;
  }
  if (lobe_w <= 0.0) { lobe = Incoming(p_camera, reflect(-V, N)); lobe_w = 1.0; }
  color += lobe / lobe_w * EnvBrdf(F0, rough, nv);
  return color;
#endif
}

float Luminance(vec3 p_camera, vec3 n_camera, vec3 p_base, vec2 tex_coord, int material, int leg, vec3 footprint) {
  return dot(Radiance(p_camera, n_camera, p_base, tex_coord, material, leg, footprint), vec3(0.2126, 0.7152, 0.0722));
}

void Emit(vec3 p_camera, vec3 n_camera, vec3 p_base, vec2 tex_coord, int material, int leg, vec3 footprint) {
#if SGCAL_MODE == 0
  o_out = vec4(u_flat_value[material]);
#elif SGCAL_MODE == 1
  o_out = vec4(Luminance(p_camera, n_camera, p_base, tex_coord, material, leg, footprint));
#else
  o_out = vec4(p_camera.z, float(leg), float(material), 1.0);
#endif
}
)";

const char* const kMeshFragment = R"(
in vec3 v_p_camera;
in vec3 v_n_camera;
in vec3 v_p_base;
in vec2 v_tex;
flat in int v_material;
flat in int v_leg;
void main() {
  vec3 footprint = vec3(fwidth(v_tex.y * 900.0), fwidth(v_p_base.xy / 0.05));
  Emit(v_p_camera, v_n_camera, v_p_base, v_tex, v_material, v_leg, footprint);
}
)";

// Ray casting of a finite cylinder (start A, unit axis u, length L, radius R)
// from the camera centre through this sample; using gl_SamplePosition makes
// the shader run once per MSAA sample. The sample's ray comes from the
// pixel, the sample position and K (u_intrinsics = fx, fy, cx', cy' with this pass's
// sub-pixel shift), not from interpolated positions. With w = -A, the ray
// t d meets the infinite cylinder where a t^2 + 2 b t + c = 0, a = 1 - (d.u)^2,
// b = d.w - (d.u)(w.u), c = |w|^2 - (w.u)^2 - R^2; its discriminant equals
// a (R^2 - dist^2), dist the distance between the ray and the axis, which is
// computed directly (w . (d x u) / |d x u|) for a well-conditioned silhouette.
//
// Exact coverage (SGCAL_ANALYTIC 1, one pass at the pixel centres, modes 0 and
// 1): the silhouette is the strip between two image lines (u_line1, u_line2:
// a u + b v + c with a^2 + b^2 = 1, positive inside); the fraction of the
// pixel's unit square inside a line at signed distance d is, with
// A = max(|a|, |b|), B = min(|a|, |b|), e = (A + B) / 2, m = (A - B) / 2,
//   0 (d <= -e), (d + e)^2 / 2AB (d < -m), 1/2 + d / A (|d| <= m),
//   1 - (e - d)^2 / 2AB (d < e), 1 (d >= e),
// and the strip covers c1 + c2 - 1 of it (exact while the strip is wider than
// the pixel's diagonal). Within 2.5 px of an outline the pixel's value is the
// mean shading over its covered part, by quadrature across the outline (six
// rays, in the angle around the axis; see main); the part is blended over what lies
// behind it with alpha = coverage (the renderer draws the cylinders far to near).
const char* const kCylinderFragment = R"(
flat in int v_material;
flat in int v_leg;
uniform vec3 u_cyl_start;
uniform vec3 u_cyl_axis;
uniform float u_cyl_length;
uniform float u_cyl_radius;
uniform vec4 u_intrinsics;
uniform float u_image_height;
uniform mat4 u_projection;
uniform vec3 u_line1;
uniform vec3 u_line2;

vec3 Ray(vec2 p) {
  return normalize(vec3((p.x - u_intrinsics.z) / u_intrinsics.x, (p.y - u_intrinsics.w) / u_intrinsics.y, 1.0));
}

// The nearest hit of the ray t d with the finite cylinder (side or caps):
// returns t (1e30: none), the normal n and the axial position s.
float Cast(vec3 d, out vec3 n, out float s_hit) {
  vec3 A = u_cyl_start, u = u_cyl_axis;
  float R = u_cyl_radius, L = u_cyl_length;
  vec3 w = -A;
  float du = dot(d, u), wu = dot(w, u);
  float t = 1e30;
  n = vec3(0.0);
  s_hit = 0.0;
  vec3 dxu = cross(d, u);
  float a = dot(dxu, dxu);
  if (a > 1e-12) {
    float dist = dot(w, dxu) / sqrt(a);
    if (abs(dist) <= R) {
      float b = dot(d, w) - du * wu;
      float ts = (-b - sqrt(a * (R * R - dist * dist))) / a;
      float s = ts * du + wu;
      if (ts > 0.0 && s >= 0.0 && s <= L) { t = ts; s_hit = s; n = normalize(ts * d - A - s * u); }
    }
  }
  for (int e = 0; e < 2; ++e) {
    float sc = (e == 0) ? 0.0 : L;
    if (abs(du) < 1e-12) break;
    float tc = (sc - wu) / du;
    vec3 q = tc * d - A - sc * u;
    if (tc > 0.0 && tc < t && dot(q, q) <= R * R) { t = tc; s_hit = sc; n = (e == 0) ? -u : u; }
  }
  return t;
}

vec2 TexCoord(vec3 P, float s_hit) {
  vec3 u = u_cyl_axis;
  vec3 e1 = abs(u.x) < 0.9 ? normalize(cross(u, vec3(1.0, 0.0, 0.0))) : normalize(cross(u, vec3(0.0, 1.0, 0.0)));
  vec3 e2 = cross(u, e1);
  vec3 radial = P - u_cyl_start - s_hit * u;
  return vec2(s_hit, atan(dot(radial, e2), dot(radial, e1)));
}

// The texture footprint of one pixel at surface point P with normal n (see Radiance).
vec3 Footprint(vec3 P, vec3 n) {
  float cosine = max(abs(dot(n, normalize(-P))), 1e-3);
  float m_per_px = P.z / u_intrinsics.x;
  return vec3(900.0 * m_per_px / (u_cyl_radius * cosine), vec2(m_per_px / (0.05 * max(cosine, 0.05))));
}

float EdgeCoverage(float d, vec3 l) {
  float A = max(abs(l.x), abs(l.y)), B = min(abs(l.x), abs(l.y));
  float e = 0.5 * (A + B), m = 0.5 * (A - B);
  if (d >= e) return 1.0;
  if (d <= -e) return 0.0;
  if (d < -m) return (d + e) * (d + e) / (2.0 * A * B);
  if (d > m) return 1.0 - (e - d) * (e - d) / (2.0 * A * B);
  return 0.5 + d / A;
}

// The chord of the pixel's unit square at signed distance d from its centre along l's normal.
float Chord(float d, vec3 l) {
  float A = max(abs(l.x), abs(l.y)), B = min(abs(l.x), abs(l.y));
  float e = 0.5 * (A + B), m = 0.5 * (A - B);
  if (abs(d) >= e) return 0.0;
  if (abs(d) <= m) return 1.0 / A;
  return (e - abs(d)) / (A * B);
}

// The value of the cylinder's point P (normal n, axial position s) in modes 0 and 1.
float ShadePoint(vec3 P, vec3 n, float s) {
#if SGCAL_MODE == 0
  return u_flat_value[v_material];
#else
  return Luminance(P, n, u_R_base_camera * P + u_t_base_camera, TexCoord(P, s), v_material, v_leg, Footprint(P, n));
#endif
}

void main() {
  vec2 window = floor(gl_FragCoord.xy) + gl_SamplePosition;
  vec2 p = vec2(window.x - 0.5, u_image_height - window.y - 0.5);
  vec3 n;
  float s_hit;
  float t = Cast(Ray(p), n, s_hit);
  vec3 P = t * Ray(p);
#if SGCAL_MODE != 2
  if (SGCAL_ANALYTIC != 0) {  // (a program per kind of pass: llvmpipe runs both sides of a branch)
    float d1 = dot(u_line1.xy, p) + u_line1.z, d2 = dot(u_line2.xy, p) + u_line2.z;
    float coverage = clamp(EdgeCoverage(d1, u_line1) + EdgeCoverage(d2, u_line2) - 1.0, 0.0, 1.0);
    if (coverage <= 0.0) discard;
    vec3 l = d1 < d2 ? u_line1 : u_line2;
    float dl = min(d1, d2);
    float value = 0.0;
    // The point shaded when the pixel's value is one point's (ShadePoint called once, after the branches:
    // llvmpipe runs both sides of a branch).
    vec3 P1 = P, n1 = n;
    float s1 = s_hit;
    bool one_point = true;
    if (dl < 2.5) {
      // Near an outline the shading changes fast across it (the normal turns as sqrt of the distance
      // to the silhouette): its mean over the covered part of the pixel, by midpoint quadrature in the
      // angle psi around the axis, with the distance inside delta = r_px (1 - cos psi), six rays
      // weighted by the square's chord at delta and d delta / d psi.
      float e = 0.5 * (abs(l.x) + abs(l.y)), sum = 0.0, weight = 0.0;
      vec3 Pr = t < 1e30 ? P : u_cyl_start + 0.5 * u_cyl_length * u_cyl_axis;
      float r_px = max(u_cyl_radius * u_intrinsics.x / max(Pr.z, 1e-6), 1.0);
      float lo = max(dl - e, 0.0), hi = min(dl + e, 2.0 * r_px);
      float psi_lo = acos(clamp(1.0 - lo / r_px, -1.0, 1.0)), psi_hi = acos(clamp(1.0 - hi / r_px, -1.0, 1.0));
      for (int k = 0; k < 6; ++k) {
        if (hi <= lo) break;
        float psi = psi_lo + (float(k) + 0.5) / 6.0 * (psi_hi - psi_lo);
        float tau = r_px * (1.0 - cos(psi)) - dl;
        vec3 dk = Ray(p + tau * l.xy);
        vec3 nk;
        float sk;
        float tk = Cast(dk, nk, sk);
        if (tk >= 1e30) continue;
        vec3 Pk = tk * dk;
        float wk = Chord(tau, l) * r_px * sin(psi);
        sum += wk * ShadePoint(Pk, nk, sk);
        weight += wk;
        if (t >= 1e30) { t = tk; P = Pk; }
      }
      if (weight <= 0.0) {
        // A sliver thinner than the quadrature's spacing: shade the middle of the covered sliver,
        // coverage / 2 px inside the silhouette, where cos(normal, view) ~ sqrt(coverage / r_px).
        vec3 d = Ray(p), A = u_cyl_start, u = u_cyl_axis;
        float du = dot(d, u), a = 1.0 - du * du;
        if (a < 1e-12) discard;
        float tc = (dot(d, A) - du * dot(u, A)) / a, sc = tc * du - dot(u, A);
        if (sc < 0.0 || sc > u_cyl_length) discard;
        vec3 toward = -(A + sc * u);
        toward = normalize(toward - dot(toward, u) * u);
        vec3 radial = tc * d - A - sc * u;
        vec3 side = radial - dot(radial, toward) * toward;
        if (dot(side, side) <= 0.0) discard;
        side = normalize(side);
        float r_px = u_cyl_radius * u_intrinsics.x / max((A + sc * u).z, 1e-6);
        float c = clamp(sqrt(coverage / max(r_px, 1.0)), 0.02, 1.0);
        vec3 ng = sqrt(1.0 - c * c) * side + c * toward;
        P = A + sc * u + u_cyl_radius * ng;
        P1 = P, n1 = ng, s1 = sc;
      } else {
        value = sum / weight;
        one_point = false;
      }
    } else {
      if (t >= 1e30) discard;
    }
    if (one_point) value = ShadePoint(P1, n1, s1);
    vec4 clip = u_projection * vec4(P, 1.0);
    gl_FragDepth = 0.5 * clip.z / clip.w + 0.5;
    o_out = vec4(vec3(value), coverage);  // blended over what lies behind (the renderer draws far to near)
    return;
  }
#endif
  if (t >= 1e30) discard;
  vec4 clip = u_projection * vec4(P, 1.0);
  gl_FragDepth = 0.5 * clip.z / clip.w + 0.5;
  Emit(P, n, u_R_base_camera * P + u_t_base_camera, TexCoord(P, s_hit), v_material, v_leg, Footprint(P, n));
}
)";

const char* const kShadowVertex = R"(#version 450 core
layout(location = 2) in vec3 a_p_base;
uniform mat4 u_light_vp;
void main() { gl_Position = u_light_vp * vec4(a_p_base, 1.0); }
)";

const char* const kEmptyFragment = R"(#version 450 core
void main() {}
)";

// The edge band's passes draw each cylinder over the band's tiles that its image touches, not over
// its box: the cylinder's shader casts its ray from gl_FragCoord alone, so any covering geometry gives the
// same fragments. a_p_camera.xy holds the quad's corner in normalised device coordinates.
const char* const kTileVertex = R"(#version 450 core
layout(location = 0) in vec3 a_p_camera;
layout(location = 4) in int a_material;
layout(location = 5) in int a_leg;
flat out int v_material;
flat out int v_leg;
void main() {
  v_material = a_material;
  v_leg = a_leg;
  gl_Position = vec4(a_p_camera.xy, 0.0, 1.0);
}
)";

const char* const kFullscreenVertex = R"(#version 450 core
void main() {
  vec2 p = vec2((gl_VertexID == 1) ? 3.0 : -1.0, (gl_VertexID == 2) ? 3.0 : -1.0);
  gl_Position = vec4(p, 0.0, 1.0);
}
)";

const char* const kBandDepthFragment = R"(#version 450 core
uniform sampler2D u_band_mask;
void main() {
  if (texelFetch(u_band_mask, ivec2(gl_FragCoord.xy), 0).r < 0.5) discard;
  gl_FragDepth = 1.0;  // (colour writes are off)
}
)";

const char* const kAccumulateFragment = R"(#version 450 core
uniform sampler2D u_pass;
uniform float u_weight;
layout(location = 0) out float o_value;
void main() { o_value = u_weight * texelFetch(u_pass, ivec2(gl_FragCoord.xy), 0).r; }
)";

}  // namespace sgcal::shaders
