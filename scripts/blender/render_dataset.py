"""Re-render an sgcal dataset's frames in Blender Cycles, with exactly its geometry and camera.

    blender -b --factory-startup -P scripts/blender/render_dataset.py -- \
        --dataset DIR --out DIR_CYCLES [--samples 32] [--noise-dn 1] [--seed 1] [--frames N] [--shot S] [--flat]

A second renderer as a checking tool (never a dependency of sgcal's build or
tests): the images of `--dataset` (an `sgcal render` or `sgcal run` dataset)
drawn again by a path tracer whose shading sgcal's detector was not fitted to.
`--out` gets a copy of the dataset (manifest.json, scene.yaml, truth/) with
Cycles images in sgcal's format (same paths, size, bit depth), so that
`sgcal detect --dataset DIR_CYCLES --truth-report T.json` scores the detector
on them against the same exact truth (docs/render.md, "A second renderer").

Geometry, from the dataset's scene.yaml (the true platform) and each frame's
truth (T_base_effector, T_camera_base, K), computed in float64 with numpy; the
scene is built in the base frame. The same solids as scenes/platform_solids.cc:
per leg the observed body (closed cylinder), the adapter (radius 0.6 R from
half a joint radius to the body), the rod, two joint balls; the two plates;
the floor quad of render/scene_mesh.cc. Cylinders are meshed with 512
segments at the radius that keeps the polygon's area (silhouette within
2e-8 m of the true cylinder at R = 10 mm); every leg's A and B in the camera
frame are checked against the truth file to 1e-9 m before rendering.

Camera: Blender's camera matrix is inv(T_camera_base) * diag(1, -1, -1, 1);
lens = fx * 36 / width mm on a 36 mm sensor with horizontal fit; shift from
(cx, cy) with sgcal's pixel-centre convention (pixel i covers [i - 0.5, i + 0.5]):
shift_x = (W/2 - cx - 0.5) / W, shift_y = (cy + 0.5 - H/2) / W. A box pixel
filter of one pixel (the pixel's area, as sgcal's exact coverage). Lens
distortion is refused (Cycles' pinhole only).

Shading: Principled BSDF with each material's base colour, metallic and
roughness (Cycles' GGX with Fresnel, multiple bounces, environment and rim
reflections: what sgcal's shader does not have); the floor's checker
(5 cm cells, +-15 %); the other textures are left out. Lights: point
(power 4 pi x intensity, hard), area (rectangle of size_m, power
pi x intensity x area), environment (a sky brighter above: 0.35 + 0.65 x
(0.5 + 0.5 z) times colour x intensity, and the background material x the
environment seen directly, as sgcal's clear colour).

Sensor: the linear luminance Y (Rec. 709 weights) is blurred by the scene's
sensor defocus (Gaussian sigma in px), then goes through the mean of sgcal's
sensor model (--exposure sensor, the default: vignetting, exposure, quantum
efficiency, full well, gain, black level, response; the same radiometric
scale as sgcal's images, whose light units these are) or is scaled so that
the frame's median matches the sgcal image's median above the black level
(--exposure median, and when the scene's sensor is disabled), is given
Gaussian noise of --noise-dn (seeded per frame) and quantised to the image's
bits. Same inputs and seed, same images (Cycles' own seed is
the frame index plus --seed).
"""
import argparse
import json
import math
import os
import shutil
import sys

import numpy as np
import yaml

import bpy
from mathutils import Matrix
import OpenImageIO as oiio


def fail(message):
    sys.stderr.write("render_dataset.py: error: %s\n" % message)
    sys.exit(2)


def parse_args():
    argv = sys.argv[sys.argv.index("--") + 1:] if "--" in sys.argv else []
    p = argparse.ArgumentParser(prog="render_dataset.py", description=__doc__.split("\n\n")[0])
    p.add_argument("--dataset", required=True, help="sgcal dataset folder (manifest.json)")
    p.add_argument("--out", required=True, help="new folder for the Cycles copy of the dataset")
    p.add_argument("--samples", type=int, default=32, help="Cycles samples per pixel (default 32)")
    p.add_argument("--noise-dn", type=float, default=1.0, help="Gaussian image noise, DN (default 1)")
    p.add_argument("--seed", type=int, default=1, help="seed of Cycles and of the noise (default 1)")
    p.add_argument("--frames", type=int, default=0, help="render only the first N frames (default all)")
    p.add_argument("--shot", type=int, default=None, help="render only the frames of this shot_index (default all)")
    p.add_argument("--threads", type=int, default=0, help="Cycles threads (default 0: all cores)")
    p.add_argument("--exposure", choices=["sensor", "median"], default="sensor",
                   help="sensor (default): the scene's sensor model without its noise (vignetting, exposure, "
                        "quantum efficiency, full well, gain, black level, response), the same radiometric scale as "
                        "sgcal's images; median: each frame scaled so that its median matches the sgcal image's "
                        "(before 2026-12-22 the only way; also used when the scene's sensor is disabled)")
    p.add_argument("--flat", action="store_true",
                   help="geometry check: the observed leg bodies emit 1, everything else 0, no lights, sensor or noise; "
                        "pixel values are the bodies' coverage (scripts/blender/check_geometry.py measures the "
                        "silhouettes against the truth)")
    a = p.parse_args(argv)
    if a.samples < 1 or a.samples > 65536:
        fail("--samples: expected 1..65536, got %d" % a.samples)
    if not (a.noise_dn >= 0.0 and math.isfinite(a.noise_dn)):
        fail("--noise-dn: expected a finite value >= 0, got %s" % a.noise_dn)
    return a


def load_json(path, fmt):
    try:
        with open(path) as f:
            j = json.load(f)
    except (OSError, ValueError) as e:
        fail("%s: cannot read JSON: %s" % (path, e))
    if j.get("format") != fmt:
        fail("%s: field 'format': expected \"%s\", got %r" % (path, fmt, j.get("format")))
    return j


def unit(v):
    v = np.asarray(v, dtype=np.float64)
    return v / np.linalg.norm(v)


def transform(T, p):
    return T[:3, :3] @ p + T[:3, 3]


# ---------------------------------------------------------------- geometry (float64)

class Platform:
    def __init__(self, spec, path):
        try:
            self.A = np.array(spec["base_joints_m"], dtype=np.float64)
            self.B = np.array(spec["effector_joints_m"], dtype=np.float64)
            leg = spec["leg"]
            self.R = float(leg["radius_m"])
            self.section = [float(x) for x in leg["observed_section_m"]]
            self.rod_R = float(leg["rod_radius_m"])
            self.joint_R = float(leg["joint_radius_m"])
            plates = spec["plates"]
            self.base_radius = float(plates["base_radius_m"])
            self.base_thickness = float(plates["base_thickness_m"])
            self.eff_radius = float(plates["effector_radius_m"])
            self.eff_thickness = float(plates["effector_thickness_m"])
        except (KeyError, TypeError, ValueError) as e:
            fail("%s: field 'platform': expected the platform of docs/scene-format.md, got %s" % (path, e))
        if self.A.shape != (6, 3) or self.B.shape != (6, 3):
            fail("%s: field 'platform.base_joints_m': expected 6 joints of 3 coordinates" % path)

    def floor_height(self):
        return -self.joint_R - self.base_thickness - 0.002  # render/scene_mesh.cc FloorHeight

    def solids(self, T_base_effector):
        """(kind, from, to, radius, material, caps) as scenes/platform_solids.cc."""
        out = []
        for j in range(6):
            A = self.A[j]
            B = transform(T_base_effector, self.B[j])
            L = np.linalg.norm(B - A)
            u = (B - A) / L
            out.append(("cylinder", A + self.section[0] * u, A + self.section[1] * u, self.R, "leg_body", True))
            if self.section[0] > 0.5 * self.joint_R:
                out.append(("cylinder", A + 0.5 * self.joint_R * u, A + self.section[0] * u, 0.6 * self.R, "joints", False))
            if L - 0.5 * self.joint_R > self.section[1]:
                out.append(("cylinder", A + self.section[1] * u, A + (L - 0.5 * self.joint_R) * u, self.rod_R, "leg_rod", False))
            out.append(("sphere", A, A, self.joint_R, "joints", False))
            out.append(("sphere", B, B, self.joint_R, "joints", False))
        top = -self.joint_R
        out.append(("cylinder", np.array([0, 0, top - self.base_thickness]), np.array([0, 0, top]), self.base_radius,
                    "base_plate", True))
        out.append(("cylinder", transform(T_base_effector, np.array([0, 0, self.joint_R])),
                    transform(T_base_effector, np.array([0, 0, self.joint_R + self.eff_thickness])), self.eff_radius,
                    "effector_plate", True))
        return out


def cylinder_mesh(p0, p1, radius, caps, segments=512):
    axis = p1 - p0
    u = unit(axis)
    a = unit(np.cross(u, [1.0, 0.0, 0.0] if abs(u[0]) < 0.9 else [0.0, 1.0, 0.0]))
    b = np.cross(u, a)
    # The radius whose polygon has the circle's area: its silhouette is within R (1 - cos(pi/n)) / 2 of the circle's.
    r = radius * math.sqrt(2.0 * math.pi / (segments * math.sin(2.0 * math.pi / segments)))
    t = 2.0 * math.pi * np.arange(segments) / segments
    ring = r * (np.outer(np.cos(t), a) + np.outer(np.sin(t), b))
    verts = np.vstack([p0 + ring, p1 + ring])
    faces = [(i, (i + 1) % segments, segments + (i + 1) % segments, segments + i) for i in range(segments)]
    if caps:
        faces.append(tuple(reversed(range(segments))))
        faces.append(tuple(range(segments, 2 * segments)))
    return verts, faces


def sphere_mesh(centre, radius, rings=64, segments=128):
    verts, faces = [], []
    for i in range(1, rings):
        th = math.pi * i / rings
        for k in range(segments):
            ph = 2.0 * math.pi * k / segments
            verts.append(centre + radius * np.array([math.sin(th) * math.cos(ph), math.sin(th) * math.sin(ph), math.cos(th)]))
    top, bottom = len(verts), len(verts) + 1
    verts += [centre + [0, 0, radius], centre - [0, 0, radius]]
    for i in range(rings - 2):
        for k in range(segments):
            a, b = i * segments + k, i * segments + (k + 1) % segments
            faces.append((a, b, b + segments, a + segments))
    for k in range(segments):
        faces.append((top, (k + 1) % segments, k))
        last = (rings - 2) * segments
        faces.append((bottom, last + k, last + (k + 1) % segments))
    return np.array(verts), faces


# ---------------------------------------------------------------- Blender scene

def material(name, m, env_floor_checker=False):
    mat = bpy.data.materials.new(name)
    mat.use_nodes = True
    nodes, links = mat.node_tree.nodes, mat.node_tree.links
    bsdf = nodes["Principled BSDF"]
    rgb = list(m.get("base_color_rgb", [0.5, 0.5, 0.5])) + [1.0]
    bsdf.inputs["Base Color"].default_value = rgb
    bsdf.inputs["Metallic"].default_value = float(m.get("metallic", 0.0))
    bsdf.inputs["Roughness"].default_value = float(m.get("roughness", 0.5))
    if env_floor_checker and m.get("texture") == "checker":
        # sgcal's floor: 5 cm cells in the base xy, albedo x 1.15 where floor(x / 5 cm) + floor(y / 5 cm)
        # is even, x 0.85 where odd. Cycles' checker has cells of one unit and gives Color1 where
        # (|xi| even == |yi| even) == (|zi| odd): with z scaled to 0, Color1 is on the odd cells. (Before
        # 2026-12-22 the cells were 10 cm and their phase followed the floor's height.)
        coord = nodes.new("ShaderNodeTexCoord")
        checker = nodes.new("ShaderNodeTexChecker")
        checker.inputs["Scale"].default_value = 1.0
        mapping = nodes.new("ShaderNodeMapping")
        mapping.inputs["Scale"].default_value = (20.0, 20.0, 0.0)
        links.new(coord.outputs["Object"], mapping.inputs["Vector"])
        links.new(mapping.outputs["Vector"], checker.inputs["Vector"])
        checker.inputs["Color1"].default_value = [c * 0.85 for c in rgb[:3]] + [1.0]
        checker.inputs["Color2"].default_value = [c * 1.15 for c in rgb[:3]] + [1.0]
        links.new(checker.outputs["Color"], bsdf.inputs["Base Color"])
    return mat


def emission(name, value):
    mat = bpy.data.materials.new(name)
    mat.use_nodes = True
    nodes, links = mat.node_tree.nodes, mat.node_tree.links
    nodes.remove(nodes["Principled BSDF"])
    e = nodes.new("ShaderNodeEmission")
    e.inputs["Color"].default_value = (value, value, value, 1.0)
    e.inputs["Strength"].default_value = 1.0
    links.new(e.outputs["Emission"], nodes["Material Output"].inputs["Surface"])
    return mat


def add_object(name, verts, faces, mat, smooth):
    mesh = bpy.data.meshes.new(name)
    mesh.from_pydata([tuple(v) for v in verts], [], faces)
    mesh.update()
    if smooth:
        mesh.polygons.foreach_set("use_smooth", [True] * len(mesh.polygons))
        mesh.use_auto_smooth = True
        mesh.auto_smooth_angle = math.radians(40.0)
    mesh.materials.append(mat)
    obj = bpy.data.objects.new(name, mesh)
    bpy.context.scene.collection.objects.link(obj)
    return obj


def world(lights, materials):
    env = np.zeros(3)
    for l in lights:
        if l.get("type") == "environment":
            env += float(l.get("intensity", 1.0)) * np.array(l.get("color_rgb", [1, 1, 1]), dtype=np.float64)
    w = bpy.data.worlds.new("sgcal")
    bpy.context.scene.world = w
    w.use_nodes = True
    nodes, links = w.node_tree.nodes, w.node_tree.links
    bg = nodes["Background"]
    coord = nodes.new("ShaderNodeTexCoord")
    sep = nodes.new("ShaderNodeSeparateXYZ")
    links.new(coord.outputs["Generated"], sep.inputs["Vector"])
    ramp = nodes.new("ShaderNodeMapRange")  # z in [-1, 1] -> 0.35 .. 1
    ramp.inputs["From Min"].default_value = -1.0
    ramp.inputs["From Max"].default_value = 1.0
    ramp.inputs["To Min"].default_value = 0.35
    ramp.inputs["To Max"].default_value = 1.0
    links.new(sep.outputs["Z"], ramp.inputs["Value"])
    sky = nodes.new("ShaderNodeMixRGB")
    sky.blend_type = "MULTIPLY"
    sky.inputs["Fac"].default_value = 1.0
    sky.inputs["Color1"].default_value = list(env) + [1.0]
    links.new(ramp.outputs["Result"], sky.inputs["Color2"])
    direct = np.array(materials.get("background", {}).get("base_color_rgb", [0, 0, 0]), dtype=np.float64) * env
    path = nodes.new("ShaderNodeLightPath")
    mix = nodes.new("ShaderNodeMixRGB")
    links.new(path.outputs["Is Camera Ray"], mix.inputs["Fac"])
    links.new(sky.outputs["Color"], mix.inputs["Color1"])
    mix.inputs["Color2"].default_value = list(direct) + [1.0]
    links.new(mix.outputs["Color"], bg.inputs["Color"])
    bg.inputs["Strength"].default_value = 1.0


def add_lights(lights):
    for i, l in enumerate(lights):
        kind = l.get("type")
        if kind == "environment":
            continue
        colour = [float(c) for c in l.get("color_rgb", [1, 1, 1])]
        intensity = float(l.get("intensity", 1.0))
        if kind == "point":
            data = bpy.data.lights.new("light%d" % i, type="POINT")
            data.energy = 4.0 * math.pi * intensity
            data.shadow_soft_size = 0.0
        elif kind == "area":
            data = bpy.data.lights.new("light%d" % i, type="AREA")
            sx, sy = [float(s) for s in l.get("size_m", [0.5, 0.5])]
            data.shape = "RECTANGLE"
            data.size, data.size_y = sx, sy
            data.energy = math.pi * intensity * sx * sy
        else:
            fail("scene.yaml: field 'lights[%d].type': expected point, area or environment, got %r" % (i, kind))
        data.color = colour
        obj = bpy.data.objects.new("light%d" % i, data)
        M = np.eye(4)
        M[:3, 3] = l["position_m"]
        if kind == "area":
            z = -unit(l.get("direction", [0, 0, -1]))  # the light emits along its -z
            x = unit(np.cross([0.0, 1.0, 0.0] if abs(z[1]) < 0.9 else [1.0, 0.0, 0.0], z))
            M[:3, :3] = np.column_stack([x, np.cross(z, x), z])
        obj.matrix_world = Matrix([list(r) for r in M])
        bpy.context.scene.collection.objects.link(obj)


def set_camera(cam, K, width, height, T_camera_base):
    fx, fy, cx, cy = K[0][0], K[1][1], K[0][2], K[1][2]
    if abs(fx - fy) > 1e-9 * fx:
        fail("camera: expected square pixels (fx = fy), got fx %.6f, fy %.6f" % (fx, fy))
    data = cam.data
    data.sensor_fit = "HORIZONTAL"
    data.sensor_width = 36.0
    data.lens = fx * 36.0 / width
    data.shift_x = (width / 2.0 - cx - 0.5) / width
    data.shift_y = (cy + 0.5 - height / 2.0) / width
    data.clip_start = 0.005
    data.clip_end = 100.0
    T_base_camera = np.linalg.inv(np.array(T_camera_base, dtype=np.float64))
    M = T_base_camera @ np.diag([1.0, -1.0, -1.0, 1.0])
    cam.matrix_world = Matrix([list(r) for r in M])


# ---------------------------------------------------------------- images

def sensor_mean_dn(Y, sensor, stored_bits, scene_path):
    """The mean of render/sensor_model.cc's response to luminance Y (defocus already applied): photons
    exposure_photons x V(r) x Y, V(r) = 1 - vignetting (r / r_corner)^2 about the image centre; charge
    qe x photons, at most full_well_e; DN = gain x charge + black level, through the response
    (gamma), at most 2^bits - 1; stored at stored_bits (16 when exposures are averaged). Returns the
    DN and the scale at the centre (DN per unit of luminance)."""
    def field(name):
        if name not in sensor:
            fail("%s: field 'sensor.%s': expected a value (the dataset's scene file is written in full)" % (scene_path, name))
        return float(sensor[name])
    photons, qe, full_well = field("exposure_photons"), field("quantum_efficiency"), field("full_well_e")
    gain, black, gamma, vignetting = field("gain_dn_per_e"), field("black_level_dn"), field("gamma"), field("vignetting")
    y_max = float((1 << int(field("bits"))) - 1)
    h, w = Y.shape
    cx, cy = 0.5 * (w - 1), 0.5 * (h - 1)
    rr, cc = np.mgrid[0:h, 0:w]
    V = 1.0 - vignetting * ((cc - cx) ** 2 + (rr - cy) ** 2) / (cx * cx + cy * cy)
    e = np.clip(qe * photons * V * np.maximum(Y, 0.0), 0.0, full_well)
    y = gain * e + black
    if gamma != 1.0:
        y = y_max * np.clip(y / y_max, 0.0, 1.0) ** (1.0 / gamma)
    y = np.clip(y, 0.0, y_max)
    out_scale = float((1 << stored_bits) - 1) / y_max
    return y * out_scale, gain * qe * photons * out_scale


def gaussian_blur(img, sigma):
    if sigma <= 0.0:
        return img
    r = max(1, int(math.ceil(3.0 * sigma)))
    k = np.exp(-0.5 * (np.arange(-r, r + 1) / sigma) ** 2)
    k /= k.sum()
    for axis in (0, 1):
        padded = np.pad(img, [(r, r) if a == axis else (0, 0) for a in (0, 1)], mode="edge")
        acc = np.zeros_like(img)
        for i, w in enumerate(k):
            acc += w * (padded[i:i + img.shape[0], :] if axis == 0 else padded[:, i:i + img.shape[1]])
        img = acc
    return img


def read_gray(path):
    buf = oiio.ImageBuf(path)
    px = buf.get_pixels(oiio.FLOAT)
    if px is None or px.size == 0:
        fail("%s: cannot read the image: %s" % (path, buf.geterror()))
    return np.asarray(px, dtype=np.float64)[:, :, 0]


def write_gray(path, values, bits):
    """DN values (integers) as sgcal writes them: 8-bit PNG, or 16-bit holding `bits` significant bits."""
    container = 255.0 if bits <= 8 else 65535.0
    h, w = values.shape
    buf = oiio.ImageBuf(oiio.ImageSpec(w, h, 1, oiio.FLOAT))
    buf.set_pixels(oiio.ROI(0, w, 0, h, 0, 1, 0, 1), np.ascontiguousarray((values / container).reshape(h, w, 1), dtype=np.float32))
    if not buf.write(path, oiio.UINT8 if bits <= 8 else oiio.UINT16):
        fail("%s: cannot write: %s" % (path, buf.geterror()))


def main():
    a = parse_args()
    manifest_path = os.path.join(a.dataset, "manifest.json")
    manifest = load_json(manifest_path, "sgcal-dataset")
    scene_path = os.path.join(a.dataset, manifest.get("scene", "scene.yaml"))
    try:
        with open(scene_path) as f:
            scene = yaml.safe_load(f)
    except (OSError, yaml.YAMLError) as e:
        fail("%s: cannot read the scene: %s" % (scene_path, e))
    if scene.get("distractors"):
        fail("%s: field 'distractors': not drawn by this script yet (expected none)" % scene_path)
    if os.path.exists(a.out) and os.listdir(a.out):
        fail("--out %s: expected a new or empty folder" % a.out)
    platform = Platform(scene.get("platform", {}), scene_path)
    materials = scene.get("materials", {})
    sensor = scene.get("sensor", {})
    frames = [f for f in manifest["frames"] if a.shot is None or f.get("shot_index") == a.shot][: a.frames or None]
    if not frames:
        fail("%s: no frame to render (--shot %s, --frames %d)" % (manifest_path, a.shot, a.frames))

    # The copy: manifest (the frames rendered), scene, truth; images below.
    os.makedirs(a.out, exist_ok=True)
    shutil.copyfile(scene_path, os.path.join(a.out, os.path.basename(scene_path)))
    out_manifest = dict(manifest)
    out_manifest["frames"] = frames
    out_manifest["renderer"] = {"name": "blender-cycles", "version": bpy.app.version_string, "samples": a.samples,
                                "noise_dn": 0.0 if a.flat else a.noise_dn, "seed": a.seed,
                                "shading": "flat" if a.flat else "photoreal"}

    bpy.ops.wm.read_factory_settings(use_empty=True)
    sc = bpy.context.scene
    sc.render.engine = "CYCLES"
    sc.cycles.device = "CPU"
    sc.cycles.samples = a.samples
    sc.cycles.use_adaptive_sampling = False
    sc.cycles.use_denoising = False
    sc.cycles.pixel_filter_type = "BOX"
    sc.cycles.filter_width = 1.0
    if a.threads:
        sc.render.threads_mode = "FIXED"
        sc.render.threads = a.threads
    sc.render.resolution_percentage = 100
    sc.render.image_settings.file_format = "OPEN_EXR"
    sc.render.image_settings.color_depth = "32"
    sc.render.image_settings.color_mode = "RGB"
    sc.view_settings.view_transform = "Standard"
    if a.flat:
        bpy.context.scene.world = bpy.data.worlds.new("black")
        bpy.context.scene.world.color = (0.0, 0.0, 0.0)
        mats = {k: emission(k, 1.0 if k == "leg_body" else 0.0)
                for k in ("leg_body", "leg_rod", "joints", "base_plate", "effector_plate", "floor")}
        sc.cycles.max_bounces = 0
    else:
        world(scene.get("lights", []), materials)
        add_lights(scene.get("lights", []))
        mats = {k: material(k, v, env_floor_checker=(k == "floor")) for k, v in materials.items()}
        for k in ("leg_body", "leg_rod", "joints", "base_plate", "effector_plate", "floor"):
            mats.setdefault(k, material(k, {}))
    s = 4.0  # render/scene_mesh.h floor_half_size_m
    z = platform.floor_height()
    add_object("floor", np.array([[-s, -s, z], [s, -s, z], [s, s, z], [-s, s, z]]), [(0, 1, 2, 3)], mats["floor"], False)
    cam = bpy.data.objects.new("camera", bpy.data.cameras.new("camera"))
    sc.collection.objects.link(cam)
    sc.camera = cam

    tmp_exr = os.path.join(a.out, ".cycles_frame.exr")
    for n, entry in enumerate(frames):
        truth_path = os.path.join(a.dataset, entry["truth"])
        truth = load_json(truth_path, "sgcal-truth")
        cam_info = truth["camera"]
        if any(abs(float(d)) > 0.0 for d in cam_info.get("distortion", [])):
            fail("%s: field 'camera.distortion': expected none (Cycles renders a pinhole), got %s" %
                 (truth_path, cam_info["distortion"]))
        W, H = int(cam_info["width"]), int(cam_info["height"])
        T_cb = np.array(truth["T_camera_base"], dtype=np.float64)
        T_be = np.array(truth["T_base_effector"], dtype=np.float64)
        for leg in truth["legs"]:
            j = int(leg["index"]) - 1
            A = transform(T_cb, platform.A[j])
            B = transform(T_cb, transform(T_be, platform.B[j]))
            err = max(np.abs(A - leg["A_camera"]).max(), np.abs(B - leg["B_camera"]).max())
            if err > 1e-9:
                fail("%s: leg %d: the scene's joints give A, B %.3g m from the truth's" % (truth_path, j + 1, err))
        # This frame's solids (removed again after it).
        objs = []
        for i, (kind, p0, p1, radius, mat, caps) in enumerate(platform.solids(T_be)):
            if kind == "sphere":
                v, f = sphere_mesh(p0, radius)
            else:
                v, f = cylinder_mesh(p0, p1, radius, caps)
            objs.append(add_object("solid%d" % i, v, f, mats[mat], True))
        sc.render.resolution_x, sc.render.resolution_y = W, H
        set_camera(cam, cam_info["K"], W, H, T_cb)
        sc.cycles.seed = a.seed + n
        sc.render.filepath = tmp_exr
        bpy.ops.render.render(write_still=True)
        rgb = oiio.ImageBuf(tmp_exr).get_pixels(oiio.FLOAT)
        Y = np.asarray(rgb[:, :, 0] * 0.2126 + rgb[:, :, 1] * 0.7152 + rgb[:, :, 2] * 0.0722, dtype=np.float64)
        for o in objs:
            mesh = o.data
            bpy.data.objects.remove(o)
            bpy.data.meshes.remove(mesh)
        # Sensor: defocus, exposure matched to sgcal's image, black level, noise, quantisation.
        bits = int(truth.get("image", {}).get("bits", sensor.get("bits", 8)))
        full = float((1 << bits) - 1)
        container = 255.0 if bits <= 8 else 65535.0  # OIIO reads an image normalised to its container's range
        if a.flat:  # coverage, 16 bits
            bits, full = 16, 65535.0
            dn = np.clip(Y, 0.0, 1.0) * full
            Y = None
        black = float(sensor.get("black_level_dn", 0.0)) if sensor.get("enabled", True) else 0.0
        scale = 1.0
        if Y is not None:
            Y = gaussian_blur(Y, float(sensor.get("defocus_sigma_px", 0.0)) if sensor.get("enabled", True) else 0.0)
            rng = np.random.default_rng([a.seed, n])
            if a.exposure == "sensor" and sensor.get("enabled", True):
                dn, scale = sensor_mean_dn(Y, sensor, bits, scene_path)
                dn = dn + a.noise_dn * rng.standard_normal(Y.shape)
            else:
                reference = read_gray(os.path.join(a.dataset, entry["image"])) * container
                scale = max(np.median(reference) - black, 1.0) / max(np.median(Y), 1e-12)
                dn = black + scale * Y + a.noise_dn * rng.standard_normal(Y.shape)
        image_path = os.path.join(a.out, entry["image"])
        os.makedirs(os.path.dirname(image_path), exist_ok=True)
        write_gray(image_path, np.clip(np.rint(dn), 0.0, full), bits)
        dst_truth = os.path.join(a.out, entry["truth"])
        os.makedirs(os.path.dirname(dst_truth), exist_ok=True)
        shutil.copyfile(truth_path, dst_truth)
        sys.stderr.write("render_dataset.py: frame %d/%d %s (scale %.4g DN per unit)\n" % (n + 1, len(frames), entry["id"], scale))
    if os.path.exists(tmp_exr):
        os.remove(tmp_exr)
    with open(os.path.join(a.out, "manifest.json"), "w") as f:
        json.dump(out_manifest, f, indent=2)
        f.write("\n")
    print("%s: %d frames rendered by Cycles (%d samples, %.2f DN noise)" % (a.out, len(frames), a.samples, a.noise_dn))


main()
