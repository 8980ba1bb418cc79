// The randomisation spec of `sgcal dataset` (YAML; docs/commands/dataset.md)
// and the draw of one frame from it.
//
// Frame i of a dataset depends only on (seed, i), the spec and the base scene:
//   s_i = CounterHash(seed, "DATASET", i)
//   platform source `random`: the scene RandomScene(s_i, spec ranges) (a
//     platform from a 0.1 m micro hexapod to a 1.5 m simulator, its camera
//     ring, lights and materials; scenes/random_scene.h), its parameters
//     optionally perturbed; source `scene`: the base scene as it is;
//   camera: one of the scene's cameras, uniformly; pose: uniform in the box
//     around home (translation a fraction of the base radius, roll-pitch-yaw)
//     and inside the workspace; lights dropped or tinted, the background
//     textured, distractors placed (cylinders, cables and spheres around the
//     platform, and an occluder between the camera and the platform), and a
//     sensor drawn from the spec's ranges;
//   split: train / val / test from CounterHash(seed, "SPLIT", i) alone, so a
//     frame keeps its split whatever the spec or the count.
// Every key has a default (DefaultDatasetSpecYaml() documents them all) and
// the file is checked strictly: unknown keys, wrong types, min > max,
// negative sizes and probabilities outside [0, 1] are InputErrors naming the
// file, the field and its line.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "scenes/random_scene.h"
#include "scenes/scene.h"

namespace sgcal {

struct DatasetSpec {
  // platform
  std::string platform_source = "random";  // random | scene
  // Platform, cameras, lights, materials of a random platform: `sgcal scene random`'s ranges, with the
  // piston rod's radius drawn too.
  RandomSceneOptions scene = [] {
    RandomSceneOptions o;
    o.rod_radius_ratio = {0.35, 0.65};
    return o;
  }();
  double parameter_perturbation_fraction = 0.0;  // uniform noise on the 30 parameters, times the base radius
  // poses
  double translation_half_range_fraction = 0.15;  // of the base radius, per axis
  Vec3 rotation_half_range_rad{0.12, 0.12, 0.2};  // roll, pitch, yaw
  double stroke_margin_fraction = 0.005;          // of the stroke, kept from each end
  // lighting
  double light_drop_probability = 0.0;  // each point / area light removed (at least one stays)
  double light_colour_jitter = 0.0;     // RGB of each light times U[1 - c, 1] per channel
  // background
  std::vector<std::string> background_textures{"none"};  // drawn uniformly
  // distractors: cylinders (rods, cables), boxes and spheres that are not legs, around the platform
  int min_distractors = 0, max_distractors = 2;
  DrawRange distractor_radius_fraction{0.02, 0.08};  // of r
  DrawRange distractor_length_fraction{0.3, 1.5};    // of r
  double cable_probability = 0.3;                    // a thin cylinder: radius x 0.15
  double sphere_probability = 0.2;
  double box_probability = 0.2;                      // a box: the length by 2 radius by 1-4 radius
  std::vector<std::string> distractor_materials{"leg_body", "leg_rod", "joints", "base_plate"};
  double occluder_probability = 0.2;  // one more cylinder between the camera and the platform
  // sensor (scenes/sensor.h): drawn per frame
  double sensor_probability = 1.0;  // the sensor model on; off: the noiseless 16-bit radiance
  DrawRange exposure_photons{8000.0, 16000.0};
  DrawRange dark_noise_e{4.0, 12.0};
  DrawRange prnu{0.0, 0.01};
  DrawRange gamma{1.0, 1.0};
  DrawRange vignetting{0.0, 0.3};
  DrawRange defocus_sigma_px{0.3, 1.0};
  std::vector<int> bits{8};  // drawn uniformly; the gain keeps full scale at the full well
  // render
  std::string shading = "photoreal";  // photoreal | flat
  int samples_per_pixel = 1;
  // split
  double train_fraction = 0.8, val_fraction = 0.1, test_fraction = 0.1;

  std::string Validate() const;  // empty when usable
};

// The spec in `file` (YAML); a missing key keeps its default. InputError names
// the file, the field and the line of the first problem.
DatasetSpec ParseDatasetSpec(const std::string& yaml_text, const std::string& file);
DatasetSpec LoadDatasetSpecFile(const std::string& path);

// The resolved spec, every key written (numbers round-trip exactly): what a
// dataset stores as spec.yaml and what shards are compared by.
std::string DatasetSpecToYaml(const DatasetSpec& spec);

// The default spec with a comment on every key (`sgcal dataset --print-default-spec`).
std::string DefaultDatasetSpecYaml();

struct DatasetFrame {
  Scene scene;                  // the frame's world (all its cameras)
  int camera_placement = 0;     // the camera this frame looks through
  Iso3 T_base_effector = Iso3::Identity();
  std::string split;            // train | val | test
};

// Frame `index` of the dataset (seed, spec, base). RunError when no pose of
// the workspace box is found (a spec whose box misses the workspace).
DatasetFrame DrawDatasetFrame(const DatasetSpec& spec, const Scene& base, std::uint64_t seed, std::int64_t index);

// The split of frame `index`, from (seed, index) and the fractions alone.
std::string DatasetSplit(const DatasetSpec& spec, std::uint64_t seed, std::int64_t index);

}  // namespace sgcal
