#include "scenes/outline_visibility.h"

#include <algorithm>
#include <cmath>

namespace sgcal {
namespace {

constexpr double kNoHit = std::numeric_limits<double>::infinity();

// Smallest t in (0, inf) where the ray t d meets the finite cylinder [P0, P0 + L u] of radius R, side or caps.
double RayCylinder(const Vec3& d, const Vec3& P0, const Vec3& u, double L, double R) {
  const Vec3 w = -P0;
  const double du = d.dot(u), wu = w.dot(u);
  double best = kNoHit;
  const Vec3 dxu = d.cross(u);
  const double a = dxu.squaredNorm();
  if (a > 1e-18) {
    const double dist = w.dot(dxu) / std::sqrt(a);
    if (std::abs(dist) <= R) {
      const double b = d.dot(w) - du * wu;
      const double root = std::sqrt(a * (R * R - dist * dist));
      for (double t : {(-b - root) / a, (-b + root) / a}) {
        const double s = t * du + wu;
        if (t > 0.0 && s >= 0.0 && s <= L) best = std::min(best, t);
      }
    }
  }
  if (std::abs(du) > 1e-15) {
    for (double sc : {0.0, L}) {
      const double t = (sc - wu) / du;
      if (t > 0.0 && (t * d - P0 - sc * u).squaredNorm() <= R * R) best = std::min(best, t);
    }
  }
  return best;
}

double RaySphere(const Vec3& d, const Vec3& c, double R) {
  const double b = d.dot(c), disc = b * b - (c.squaredNorm() - R * R);
  if (disc < 0.0) return kNoHit;
  const double t0 = b - std::sqrt(disc), t1 = b + std::sqrt(disc);
  return t0 > 0.0 ? t0 : (t1 > 0.0 ? t1 : kNoHit);
}

// Smallest t > 0 where the ray t d meets the box [0, L] x [-a, a] x [-b, b] in
// the frame (u, v, u x v) at P0 (slabs).
double RayBox(const Vec3& d, const Vec3& P0, const Vec3& u, const Vec3& v, double L, double a, double b) {
  const Vec3 w = u.cross(v);
  const Vec3 o(-P0.dot(u), -P0.dot(v), -P0.dot(w)), dir(d.dot(u), d.dot(v), d.dot(w));
  const double lo[3] = {0.0, -a, -b}, hi[3] = {L, a, b};
  double t0 = 0.0, t1 = kNoHit;
  for (int i = 0; i < 3; ++i) {
    if (std::abs(dir[i]) < 1e-15) {
      if (o[i] < lo[i] || o[i] > hi[i]) return kNoHit;
      continue;
    }
    double ta = (lo[i] - o[i]) / dir[i], tb = (hi[i] - o[i]) / dir[i];
    if (ta > tb) std::swap(ta, tb);
    t0 = std::max(t0, ta);
    t1 = std::min(t1, tb);
    if (t0 > t1) return kNoHit;
  }
  return t0 > 0.0 ? t0 : (t1 > 0.0 ? t1 : kNoHit);
}

}  // namespace

std::vector<CameraSolid> SolidsInCamera(const Platform& platform, const Iso3& T, const Iso3& T_camera_base,
                                        const std::vector<Solid>& extra) {
  std::vector<CameraSolid> out;
  std::vector<Solid> solids = PlatformSolids(platform, T);
  solids.insert(solids.end(), extra.begin(), extra.end());
  for (const Solid& s : solids) {
    const Vec3 a = T_camera_base * s.from_base;
    if (s.kind == Solid::Kind::kSphere) {
      out.push_back({s.kind, a, Vec3::Zero(), 0.0, s.radius_m, s.leg, Vec3::Zero(), 0.0});
    } else {
      const Vec3 b = T_camera_base * s.to_base;
      out.push_back({s.kind, a, (b - a).normalized(), (b - a).norm(), s.radius_m, s.leg,
                     T_camera_base.linear() * s.side_base, s.half_depth_m});
    }
  }
  return out;
}

double RayDistance(const CameraSolid& s, const Vec3& d) {
  switch (s.kind) {
    case Solid::Kind::kCylinder: return RayCylinder(d, s.p, s.u, s.length_m, s.radius_m);
    case Solid::Kind::kSphere: return RaySphere(d, s.p, s.radius_m);
    case Solid::Kind::kBox: return RayBox(d, s.p, s.u, s.v, s.length_m, s.radius_m, s.half_depth_m);
  }
  return kNoHit;
}

bool HiddenByOtherPart(const std::vector<CameraSolid>& solids, const Vec3& P, int leg) {
  const double t_point = P.norm();
  const Vec3 d = P / t_point;
  for (const CameraSolid& s : solids) {
    if (s.leg == leg) continue;  // a convex leg does not hide its own outline
    if (RayDistance(s, d) < t_point * (1.0 - 1e-9)) return true;
  }
  return false;
}

std::array<std::vector<OutlineSample>, 2> ClassifyOutline(const std::vector<CameraSolid>& solids,
                                                          const PinholeIntrinsics& k, int leg, const LegImage& image,
                                                          const OutlineClassOptions& o) {
  std::array<std::vector<OutlineSample>, 2> out;
  const double W = o.half_width_px;
  const int n = std::max(1, o.samples_per_line);
  const int steps = static_cast<int>(std::ceil(W));
  constexpr int kBackground = -1, kOwn = -2;
  for (size_t i = 0; i < 2; ++i) {
    out[i].assign(static_cast<size_t>(n), OutlineSample::kClear);
    const auto& seg = image.segments_px[i];
    const Eigen::Vector3d& l = image.lines_px[i];
    const Vec2 normal(l.x(), l.y());
    // The leg's inside is on the side of the other outline.
    const auto& other = image.segments_px[1 - i];
    const Vec2 other_mid = 0.5 * (other[0] + other[1]);
    const double inside_sign = normal.dot(other_mid) + l.z() >= 0.0 ? 1.0 : -1.0;
    const Vec2 inward = inside_sign * normal;
    const Eigen::Vector3d lo = image.lines_px[1 - i];
    // Only the solids whose bounding sphere's image comes within W px of the segment can matter.
    std::vector<const CameraSolid*> near;
    const Vec2 dir = (seg[1] - seg[0]).normalized();
    const double len = (seg[1] - seg[0]).norm();
    for (const CameraSolid& s : solids) {
      const Vec3 c = s.kind == Solid::Kind::kSphere ? s.p : Vec3(s.p + 0.5 * s.length_m * s.u);
      const double rb = s.kind == Solid::Kind::kSphere ? s.radius_m
                        : s.kind == Solid::Kind::kCylinder
                            ? std::hypot(0.5 * s.length_m, s.radius_m)
                            : std::hypot(0.5 * s.length_m, std::hypot(s.radius_m, s.half_depth_m));
      if (c.z() - rb <= 1e-6) { near.push_back(&s); continue; }
      // |(x + v)/(z + v_z) - x/z| <= rb (z + |c_xy|) / (z (z - rb)) for |v| <= rb (normalised image).
      const double r_px = std::max(k.fx, k.fy) * rb * (c.z() + c.head<2>().norm()) / (c.z() * (c.z() - rb));
      const Vec2 cp(k.fx * c.x() / c.z() + k.cx, k.fy * c.y() / c.z() + k.cy);
      const double along = std::clamp(dir.dot(cp - seg[0]), 0.0, len);
      if ((cp - (seg[0] + along * dir)).norm() <= W + r_px + 1.0) near.push_back(&s);
    }
    struct Hit {
      int which;
      double t;
    };
    auto hit = [&](const Vec2& px) {
      const Vec3 d = Vec3((px.x() - k.cx) / k.fx, (px.y() - k.cy) / k.fy, 1.0).normalized();
      Hit h{kBackground, kNoHit};
      for (const CameraSolid* s : near) {
        const double t = RayDistance(*s, d);
        if (t < h.t) h = {s->leg == leg ? kOwn : static_cast<int>(s - solids.data()), t};
      }
      return h;
    };
    auto label = [&](const Vec2& px) { return hit(px).which; };
    for (int s = 0; s < n; ++s) {
      const Vec2 p = seg[0] + (len * (s + 0.5) / n) * dir;
      // Inside: the leg's own surface up to W px or up to the other outline, whichever is nearer.
      const double width = std::abs(lo.x() * p.x() + lo.y() * p.y() + lo.z());
      const Hit inner = hit(p + 0.5 * inward);
      if (inner.which != kOwn) {
        out[i][static_cast<size_t>(s)] = OutlineSample::kHidden;
        continue;
      }
      bool clear = true;
      for (int j = 1; j <= steps && clear; ++j) {
        const double off = std::min<double>(j, W);
        if (off < width - 0.5 && label(p + off * inward) != kOwn) clear = false;
      }
      // Outside: one thing only (background, or one part behind) across the band.
      // What shows just outside must lie behind the leg: a part in front whose silhouette runs along the
      // outline hides it (the outline point is behind that part's edge).
      const Hit outer = hit(p - 0.5 * inward);
      const int first = outer.which;
      if (first == kOwn) clear = false;  // numerically on the outline of a leg seen end-on
      if (first != kBackground && outer.t < inner.t) {
        out[i][static_cast<size_t>(s)] = OutlineSample::kHidden;
        continue;
      }
      for (int j = 1; j <= steps && clear; ++j)
        if (label(p - std::min<double>(j, W) * inward) != first) clear = false;
      if (!clear) out[i][static_cast<size_t>(s)] = OutlineSample::kCluttered;
    }
  }
  return out;
}

}  // namespace sgcal
