// The platform at one pose, for the rasteriser.
//
// Parts: per leg the observed body (the cylinder of radius R over the
// observed section, with end caps), a thinner adapter from the base joint to
// the body, the piston rod from the body to the effector joint, and the two
// joint balls; the base and effector plates; the floor.
//
// The legs' cylinders are drawn analytically: each is a bounding box whose
// fragments cast the sample's ray at the exact cylinder (shaders.cc), so the
// silhouette is the true cylinder's for every sample, with no tessellation
// error. The other parts are triangle meshes. Vertices are built in double
// in the base frame and converted to the camera frame in double before
// rounding to float.
#pragma once

#include <cstdint>
#include <vector>

#include "scenes/platform_solids.h"
#include "scenes/scene.h"

namespace sgcal {

// Material slots, in MaterialParts() order.
enum MaterialSlot : std::int32_t {
  kLegBody = kPartLegBody,
  kLegRod = kPartLegRod,
  kJoints = kPartJoint,
  kBasePlate = kPartBasePlate,
  kEffectorPlate = kPartEffectorPlate,
  kFloor = 5,
  kBackground = 6,
  kNumMaterialSlots = 7
};

struct MeshVertex {
  float p_camera[3];
  float n_camera[3];
  float p_base[3];
  float tex[2];        // along the part's axis (m), around it (rad)
  std::int32_t material;
  std::int32_t leg;    // 1..6 for leg parts, 0 otherwise
};

// What is drawn is scenes/platform_solids.h's PlatformSolids (meshed, or ray cast for the legs).

// A finite cylinder drawn by ray casting, with its bounding box's triangles.
struct CylinderImpostor {
  Vec3 start_camera;  // axis point at the start of the cylinder
  Vec3 u_camera;      // unit axis direction
  double length_m = 0.0;
  double radius_m = 0.0;
  std::int32_t material = 0;
  std::int32_t leg = 0;
  int first_vertex = 0;  // its 36 box vertices in PlatformMesh::vertices
};

struct PlatformMesh {
  std::vector<MeshVertex> vertices;  // triangles of the meshed parts, then the impostors' boxes
  int mesh_vertex_count = 0;         // the meshed parts come first
  std::vector<CylinderImpostor> cylinders;
};

struct MeshOptions {
  int body_segments = 1024;  // only for meshed legs (analytic_legs = false)
  int rod_segments = 256;
  bool analytic_legs = true;
  int sphere_segments = 32;
  int plate_segments = 256;
  double floor_half_size_m = 4.0;
  bool floor = true;  // the floor quad (the shadow maps leave it out unless the camera or a light is below it)
  // Impostor boxes grow by this many metres per metre of camera depth beyond
  // the radius (the renderer asks for 1.5 px, so that exact coverage reaches
  // every pixel the silhouette touches).
  double impostor_margin_per_m = 0.0;
};

// The platform at T_base_effector seen from T_camera_base.
// `extra` solids (base frame, leg 0: a scene's distractors) are meshed like the plates.
PlatformMesh BuildPlatformMesh(const Platform& platform, const Iso3& T_base_effector,
                                          const Iso3& T_camera_base, const MeshOptions& options = {},
                                          const std::vector<Solid>& extra = {});

// Base-frame z of the floor (below the base plate).
double FloorHeight(const Platform& platform);

}  // namespace sgcal
