#include "render/scene_mesh.h"

#include <algorithm>
#include <cmath>

#include "scenes/kinematics.h"

namespace sgcal {
namespace {

class MeshBuilder {
 public:
  MeshBuilder(const Iso3& T_camera_base, std::vector<MeshVertex>* out) : T_(T_camera_base), out_(out) {}

  void Vertex(const Vec3& p_base, const Vec3& n_base, double t0, double t1, std::int32_t material, std::int32_t leg) {
    const Vec3 pc = T_ * p_base;
    const Vec3 nc = T_.linear() * n_base;
    MeshVertex v{};
    for (int i = 0; i < 3; ++i) {
      v.p_camera[i] = static_cast<float>(pc[i]);
      v.n_camera[i] = static_cast<float>(nc[i]);
      v.p_base[i] = static_cast<float>(p_base[i]);
    }
    v.tex[0] = static_cast<float>(t0);
    v.tex[1] = static_cast<float>(t1);
    v.material = material;
    v.leg = leg;
    out_->push_back(v);
  }

  // Open or capped cylinder from `from` to `to`.
  void Cylinder(const Vec3& from, const Vec3& to, double radius, int segments, bool caps, std::int32_t material,
                std::int32_t leg) {
    const Vec3 axis = (to - from).normalized();
    const double length = (to - from).norm();
    const Vec3 e1 = axis.unitOrthogonal(), e2 = axis.cross(e1);
    auto ring = [&](int i) {
      const double a = 2.0 * M_PI * i / segments;
      return Vec3(std::cos(a) * e1 + std::sin(a) * e2);
    };
    for (int i = 0; i < segments; ++i) {
      const Vec3 r0 = ring(i), r1 = ring(i + 1);
      const double a0 = 2.0 * M_PI * i / segments, a1 = 2.0 * M_PI * (i + 1) / segments;
      const Vec3 p00 = from + radius * r0, p01 = from + radius * r1, p10 = to + radius * r0, p11 = to + radius * r1;
      Vertex(p00, r0, 0, a0, material, leg);
      Vertex(p01, r1, 0, a1, material, leg);
      Vertex(p11, r1, length, a1, material, leg);
      Vertex(p00, r0, 0, a0, material, leg);
      Vertex(p11, r1, length, a1, material, leg);
      Vertex(p10, r0, length, a0, material, leg);
      if (caps) {
        Vertex(from, -axis, 0, 0, material, leg);
        Vertex(p01, -axis, 0, a1, material, leg);
        Vertex(p00, -axis, 0, a0, material, leg);
        Vertex(to, axis, length, 0, material, leg);
        Vertex(p10, axis, length, a0, material, leg);
        Vertex(p11, axis, length, a1, material, leg);
      }
    }
  }

  void Sphere(const Vec3& centre, double radius, int segments, std::int32_t material, std::int32_t leg) {
    const int rings = segments / 2;
    auto point = [&](int i, int k) {
      const double theta = M_PI * k / rings, phi = 2.0 * M_PI * i / segments;
      return Vec3(std::sin(theta) * std::cos(phi), std::sin(theta) * std::sin(phi), std::cos(theta));
    };
    for (int k = 0; k < rings; ++k) {
      for (int i = 0; i < segments; ++i) {
        const Vec3 a = point(i, k), b = point(i + 1, k), c = point(i + 1, k + 1), d = point(i, k + 1);
        Vertex(centre + radius * a, a, k, i, material, leg);
        Vertex(centre + radius * d, d, k + 1, i, material, leg);
        Vertex(centre + radius * c, c, k + 1, i + 1, material, leg);
        Vertex(centre + radius * a, a, k, i, material, leg);
        Vertex(centre + radius * c, c, k + 1, i + 1, material, leg);
        Vertex(centre + radius * b, b, k, i + 1, material, leg);
      }
    }
  }

  // Bounding box of a cylinder, for ray casting.
  void CylinderBox(const Vec3& from, const Vec3& to, double radius, double margin_per_m, std::int32_t material,
                   std::int32_t leg) {
    const Vec3 axis = (to - from).normalized();
    const Vec3 e1 = axis.unitOrthogonal(), e2 = axis.cross(e1);
    const double z_max = std::max((T_ * from).z(), (T_ * to).z()) + radius;
    const double r = std::max(radius * 1.02, radius + margin_per_m * std::max(z_max, 0.0));
    Vec3 c[8];
    for (int i = 0; i < 8; ++i) {
      const Vec3 end = (i & 4) ? Vec3(to + 1e-4 * axis) : Vec3(from - 1e-4 * axis);
      c[i] = end + ((i & 1) ? r : -r) * e1 + ((i & 2) ? r : -r) * e2;
    }
    const int faces[6][4] = {{0, 1, 3, 2}, {4, 6, 7, 5}, {0, 4, 5, 1}, {2, 3, 7, 6}, {0, 2, 6, 4}, {1, 5, 7, 3}};
    for (const auto& f : faces) {
      const int tri[6] = {f[0], f[1], f[2], f[0], f[2], f[3]};
      for (int t : tri) Vertex(c[t], axis, 0, 0, material, leg);
    }
  }

  // A box from `from` to `to`, +- half_width along `side`, +- half_depth along axis x side.
  void Box(const Vec3& from, const Vec3& to, const Vec3& side, double half_width, double half_depth,
           std::int32_t material) {
    const Vec3 u = (to - from).normalized(), v = side.normalized(), w = u.cross(v);
    auto corner = [&](int i) {
      return Vec3(((i & 4) ? to : from) + ((i & 1) ? half_width : -half_width) * v +
                  ((i & 2) ? half_depth : -half_depth) * w);
    };
    Quad(corner(0), corner(1), corner(3), corner(2), -u, material);
    Quad(corner(4), corner(6), corner(7), corner(5), u, material);
    Quad(corner(0), corner(4), corner(5), corner(1), -w, material);
    Quad(corner(2), corner(3), corner(7), corner(6), w, material);
    Quad(corner(0), corner(2), corner(6), corner(4), -v, material);
    Quad(corner(1), corner(5), corner(7), corner(3), v, material);
  }

  void Quad(const Vec3& a, const Vec3& b, const Vec3& c, const Vec3& d, const Vec3& n, std::int32_t material) {
    Vertex(a, n, a.x(), a.y(), material, 0);
    Vertex(b, n, b.x(), b.y(), material, 0);
    Vertex(c, n, c.x(), c.y(), material, 0);
    Vertex(a, n, a.x(), a.y(), material, 0);
    Vertex(c, n, c.x(), c.y(), material, 0);
    Vertex(d, n, d.x(), d.y(), material, 0);
  }

 private:
  Iso3 T_;
  std::vector<MeshVertex>* out_;
};

}  // namespace

double FloorHeight(const Platform& platform) {
  return -platform.leg().joint_radius_m - platform.plates().base_thickness_m - 0.002;
}

PlatformMesh BuildPlatformMesh(const Platform& platform, const Iso3& T, const Iso3& T_camera_base,
                               const MeshOptions& o, const std::vector<Solid>& extra) {
  PlatformMesh result;
  std::vector<MeshVertex>& mesh = result.vertices;
  mesh.reserve(static_cast<size_t>(6 * (o.sphere_segments * o.sphere_segments * 6) + 4 * o.plate_segments * 12 + 36 * 18 + 12 +
                                   (o.analytic_legs ? 0 : 6 * (o.body_segments + 2 * o.rod_segments) * 12)));
  MeshBuilder b(T_camera_base, &mesh);
  std::vector<Solid> solids = PlatformSolids(platform, T);
  for (Solid s : extra) {
    s.leg = 0;  // never a leg: meshed, and 0 in the masks
    solids.push_back(s);
  }
  for (const Solid& solid : solids) {
    if (solid.kind == Solid::Kind::kBox) {
      b.Box(solid.from_base, solid.to_base, solid.side_base, solid.radius_m, solid.half_depth_m, solid.material);
    } else if (solid.kind == Solid::Kind::kSphere) {
      b.Sphere(solid.from_base, solid.radius_m, o.sphere_segments, solid.material, solid.leg);
    } else if (solid.leg == 0) {
      b.Cylinder(solid.from_base, solid.to_base, solid.radius_m, o.plate_segments, solid.caps, solid.material, 0);
    } else if (!o.analytic_legs) {
      const int segments = solid.material == kLegBody ? o.body_segments : o.rod_segments;
      b.Cylinder(solid.from_base, solid.to_base, solid.radius_m, segments, solid.caps, solid.material, solid.leg);
    }
  }
  const double z = FloorHeight(platform), s = o.floor_half_size_m;
  if (o.floor) b.Quad(Vec3(-s, -s, z), Vec3(s, -s, z), Vec3(s, s, z), Vec3(-s, s, z), Vec3::UnitZ(), kFloor);
  result.mesh_vertex_count = static_cast<int>(mesh.size());
  for (const Solid& c : solids) {
    if (!o.analytic_legs || c.kind != Solid::Kind::kCylinder || c.leg == 0) continue;
    CylinderImpostor imp;
    imp.start_camera = T_camera_base * c.from_base;
    imp.u_camera = T_camera_base.linear() * (c.to_base - c.from_base).normalized();
    imp.length_m = (c.to_base - c.from_base).norm();
    imp.radius_m = c.radius_m;
    imp.material = c.material;
    imp.leg = c.leg;
    imp.first_vertex = static_cast<int>(mesh.size());
    b.CylinderBox(c.from_base, c.to_base, c.radius_m, o.impostor_margin_per_m, c.material, c.leg);
    result.cylinders.push_back(imp);
  }
  return result;
}

}  // namespace sgcal
