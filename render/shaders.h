// GLSL 4.50 sources of the renderer's programs.
#pragma once

namespace sgcal::shaders {

extern const char* const kSceneVertex;      // camera-frame mesh -> clip (projection from K)
// Fragment programs are "#version 450 core\n#define SGCAL_MODE m\n", kFragmentCommon (flat, photoreal PBR with shadows and
// procedural textures, or info: camera z, leg, material) followed by one of:
extern const char* const kFragmentCommon;
extern const char* const kMeshFragment;      // triangles with interpolated attributes
extern const char* const kCylinderFragment;  // an analytic cylinder ray-cast inside its bounding box
extern const char* const kShadowVertex;     // base-frame mesh -> light clip
extern const char* const kEmptyFragment;    // depth only
extern const char* const kTileVertex;       // edge band: window-space quads over the band's tiles
extern const char* const kFullscreenVertex; // one triangle covering the viewport
extern const char* const kAccumulateFragment;  // adds a pass texture, weighted
extern const char* const kBandDepthFragment;   // depth 1 in the edge band, over a depth of 0 (early depth rejection outside it)

}  // namespace sgcal::shaders
