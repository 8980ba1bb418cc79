#!/usr/bin/python3
"""Independent check of an `sgcal dataset` folder's annotations (does not use python/sgcal_data).

    /usr/bin/python3 tests/dataset_annotations_check.py DATASET_DIR [--max-frames N] [--verbose]

Checks, per frame:
 (a) each leg's COCO RLE (truth mask_rle and the coco.json annotation) decodes, with a decoder written here
     from the COCO spec, exactly to (mask == leg index); area and bbox match; annotations exist exactly for
     the legs with a non-empty mask, with ids index*6+leg and image_id index+1.
 (b) the mask boundary lies on the analytic outline: for every in_view leg, each visible run of each outline
     line (2 px skipped at the run ends) is sampled (P = A + (s0 + t (s1 - s0)) u - eps_i R h_i, projected with
     the lens distortion); around each sample, pixel centres within 1.5 px along the local tangent and more
     than TOL px from it must be the leg (inside: the side of the other outline line, up to half the leg's
     width) or not the leg (outside, up to 2.5 px). TOL is 0.5 px on every frame: a distorted frame's mask,
     resampled nearest from a wide undistorted render (render/distortion.h, edges up to ~0.7 px off), is
     made exact along its label edges by ray casting (render/frame_output.h); the offsets are still reported
     against that resampling's reach, half a wide pixel
     per axis. Inside pixels that are not the leg are accepted only when the depth image shows a nearer
     part there (another leg, a joint ball or a plate in front of the leg's inside), and are reported.
     The tightest band (the largest |distance| of any disagreeing pixel centre, whatever its distance) is
     reported as the mask boundary's offset from the outline.
 (c) A_px / B_px equal the distorted projection of A_camera / B_camera to 1e-6 px; their visibility is 0
     exactly when outside the image or behind the camera; coco keypoints equal them; lines_px hold the
     undistorted projection of the outline; visible_segments_px are the projected ends of visible_runs;
     plucker m = A x u.
 (d) every file's SHA-256 matches manifest.json (and truth "files"), scene.yaml / spec.yaml match run.*.
Exit status 0 when everything holds, 1 otherwise (with the problems listed).
"""

import argparse
import hashlib
import json
import math
import os
import sys

import numpy as np
from PIL import Image

TOL_PX = 0.5
ALONG_PX = 1.5
END_SKIP_PX = 2.0
OUTSIDE_DEPTH_PX = 2.5
INSIDE_DEPTH_PX = 2.5
KEYPOINT_TOL_PX = 1e-6


class Problems:
    def __init__(self, limit=40):
        self.items = []
        self.count = 0
        self.limit = limit

    def add(self, text):
        self.count += 1
        if len(self.items) < self.limit:
            self.items.append(text)

    def __bool__(self):
        return self.count > 0


# --- files ----------------------------------------------------------------------------------------------

def load_json(path):
    with open(path, "rb") as f:
        return json.loads(f.read().decode("utf-8"))


def sha256_file(path):
    h = hashlib.sha256()
    with open(path, "rb") as f:
        for block in iter(lambda: f.read(1 << 20), b""):
            h.update(block)
    return h.hexdigest()


def read_mask(path):
    with Image.open(path) as im:
        if im.mode != "L":
            raise ValueError(f"{path}: expected an 8-bit grey mask, got Pillow mode {im.mode}")
        return np.array(im)


_depth_cache = {}


def read_depth(path):
    """Depth only for diagnosing disagreements (OpenImageIO imported lazily)."""
    if path not in _depth_cache:
        import OpenImageIO as oiio
        inp = oiio.ImageInput.open(path)
        if inp is None:
            raise ValueError(f"{path}: cannot open ({oiio.geterror()})")
        a = inp.read_image(oiio.FLOAT)
        inp.close()
        _depth_cache.clear()
        _depth_cache[path] = np.asarray(a, dtype=np.float32).reshape(a.shape[0], a.shape[1])
    return _depth_cache[path]


# --- COCO RLE (cocodataset.org "Data format": uncompressed RLE) ------------------------------------------

def rle_decode(rle):
    """counts alternate runs of 0 and 1, column-major (down each column), starting with 0s; size [h, w]."""
    h, w = rle["size"]
    counts = rle["counts"]
    if not isinstance(counts, list):
        raise ValueError("counts: expected the uncompressed list form")
    flat = np.zeros(h * w, dtype=bool)
    pos = 0
    value = False
    for c in counts:
        if not isinstance(c, int) or c < 0:
            raise ValueError(f"counts: run {c!r} is not a non-negative integer")
        if pos + c > h * w:
            raise ValueError(f"counts: runs exceed the {h}x{w} pixels")
        if value:
            flat[pos:pos + c] = True
        pos += c
        value = not value
    if pos != h * w:
        raise ValueError(f"counts: runs cover {pos} pixels, expected {h * w}")
    return flat.reshape(w, h).T


# --- camera -----------------------------------------------------------------------------------------------

def distort_normalised(x, y, d):
    k1, k2, p1, p2, k3 = d
    r2 = x * x + y * y
    radial = 1.0 + r2 * (k1 + r2 * (k2 + r2 * k3))
    xd = x * radial + 2.0 * p1 * x * y + p2 * (r2 + 2.0 * x * x)
    yd = y * radial + p1 * (r2 + 2.0 * y * y) + 2.0 * p2 * x * y
    return xd, yd


def project(K, d, P, distort=True):
    P = np.asarray(P, dtype=np.float64)
    x = P[..., 0] / P[..., 2]
    y = P[..., 1] / P[..., 2]
    if distort and any(v != 0.0 for v in d):
        x, y = distort_normalised(x, y, d)
    return np.stack([K[0][0] * x + K[0][1] * y + K[0][2], K[1][1] * y + K[1][2]], axis=-1)


def distortion_jacobian_px(K, d, P):
    """d(distorted px)/d(undistorted pinhole px) at camera point P (2x2)."""
    x, y = P[0] / P[2], P[1] / P[2]
    e = 1e-7
    J = np.zeros((2, 2))
    for c, (dx, dy) in enumerate(((e, 0.0), (0.0, e))):
        a = np.array(distort_normalised(x + dx, y + dy, d))
        b = np.array(distort_normalised(x - dx, y - dy, d))
        J[:, c] = (a - b) / (2 * e)
    fx, fy = K[0][0], K[1][1]
    return np.diag([fx, fy]) @ J @ np.diag([1.0 / fx, 1.0 / fy])


def outline_point(leg, plat, line, t):
    eps = (1.0, -1.0)[line]
    A = np.asarray(leg["A_camera"], dtype=np.float64)
    u = np.asarray(leg["u_camera"], dtype=np.float64)
    h = np.asarray(leg["h_camera"][line], dtype=np.float64)
    s0, s1 = plat["section_start"], plat["section_end"]
    t = np.asarray(t, dtype=np.float64)
    return A + (s0 + t[..., None] * (s1 - s0)) * u - eps * leg["radius"] * h


def runs_from_segments(leg, plat, K, d, line):
    """Fallback for truth files without visible_runs: the fractions whose projections are the segment ends."""
    runs = []
    grid = np.linspace(0.0, 1.0, 8193)
    px = project(K, d, outline_point(leg, plat, line, grid))
    for seg in leg["visible_segments_px"][line]:
        run = []
        for end in seg:
            k = int(np.argmin(np.linalg.norm(px - np.asarray(end), axis=1)))
            t = grid[k]
            for _ in range(3):  # refine along the outline
                p = project(K, d, outline_point(leg, plat, line, t))
                dp = (project(K, d, outline_point(leg, plat, line, t + 1e-6)) - p) / 1e-6
                t = t + float(np.dot(np.asarray(end) - p, dp) / np.dot(dp, dp))
            run.append(t)
        runs.append(run)
    return runs


# --- the checks ----------------------------------------------------------------------------------------------

class Stats:
    def __init__(self):
        self.frames = 0
        self.distorted_frames = 0
        self.legs_rle = 0
        self.annotations = 0
        self.legs_outline = 0
        self.runs = 0
        self.samples = 0
        self.pixels = 0
        self.pixels_in = 0
        self.pixels_out = 0
        self.agree = 0
        self.occluded_inside = 0
        self.disagree = 0
        self.band = {False: 0.0, True: 0.0}  # tightest band per distortion state
        self.tol_max = 0.0
        self.band_ratio = 0.0  # largest |distance| / nearest-resampling bound of a disagreeing pixel (distorted)
        self.keypoints = 0
        self.keypoint_err = 0.0
        self.keypoint_vis = {0: 0, 1: 0, 2: 0}
        self.line_err = 0.0
        self.vseg_err = 0.0
        self.plucker_err = 0.0
        self.files = 0
        self.runs_fallback = 0
        self.occlusion_examples = []
        self.occluders = {}
        self.status_short = []  # legs fully visible but too short, with status "occluded"
        self.occluded_end_px = 0.0  # farthest (along the outline) such a pixel is from its visible run's end


def check_outline(frame_id, t, mask, depth_path, st, problems, verbose):
    cam = t["camera"]
    K, d = cam["K"], cam["distortion"]
    W, H = cam["width"], cam["height"]
    plat = t["platform"]
    distorted = any(v != 0.0 for v in d)
    for leg in t["legs"]:
        if not leg["in_view"]:
            continue
        if leg.get("h_camera") is None:
            problems.add(f"{frame_id} leg {leg['index']}: in_view but h_camera is null")
            continue
        li = leg["index"]
        st.legs_outline += 1
        for line in (0, 1):
            if "visible_runs" in leg:
                runs = leg["visible_runs"][line]
            else:
                runs = runs_from_segments(leg, plat, K, d, line)
                st.runs_fallback += 1
            checked = {}  # (y, x) -> (|along|, signed distance inward, tol, t)
            for t0, t1 in runs:
                st.runs += 1
                # arc length along the run in pixels
                grid = np.linspace(t0, t1, 257)
                px = project(K, d, outline_point(leg, plat, line, grid))
                seglen = np.linalg.norm(np.diff(px, axis=0), axis=1)
                arc = np.concatenate([[0.0], np.cumsum(seglen)])
                L = arc[-1]
                if L <= 2 * END_SKIP_PX:
                    continue
                n_samples = max(2, int(math.ceil((L - 2 * END_SKIP_PX) / 0.5)) + 1)
                s_arc = np.linspace(END_SKIP_PX, L - END_SKIP_PX, n_samples)
                ts = np.interp(s_arc, arc, grid)
                P = outline_point(leg, plat, line, ts)
                p = project(K, d, P)
                dt = 1e-5 * max(t1 - t0, 1e-3)
                tangent = project(K, d, outline_point(leg, plat, line, ts + dt)) - \
                    project(K, d, outline_point(leg, plat, line, ts - dt))
                tangent /= np.linalg.norm(tangent, axis=1, keepdims=True)
                normal = np.stack([-tangent[:, 1], tangent[:, 0]], axis=1)
                q = project(K, d, outline_point(leg, plat, 1 - line, ts))
                side = np.sign(np.sum((q - p) * normal, axis=1))
                inward = normal * side[:, None]
                width = np.abs(np.sum((q - p) * inward, axis=1))
                st.samples += len(ts)
                r = int(math.ceil(max(INSIDE_DEPTH_PX, OUTSIDE_DEPTH_PX) + ALONG_PX)) + 1
                for k in range(len(ts)):
                    # Distorted masks are exact along their edges too (render/frame_output.h casts the edge
                    # pixels' rays), so one tolerance holds for every frame. The resampling bound is still
                    # computed, to report how far inside it the offsets lie.
                    if distorted:
                        J = distortion_jacobian_px(K, d, P[k])
                        nj = inward[k] @ J
                        bound = 0.5 * (abs(nj[0]) + abs(nj[1]))  # nearest-neighbour resampling's reach
                    else:
                        bound = 0.0
                    tol = TOL_PX
                    st.tol_max = max(st.tol_max, tol)
                    cx, cy = p[k]
                    xs = np.arange(int(math.floor(cx)) - r, int(math.floor(cx)) + r + 2)
                    ys = np.arange(int(math.floor(cy)) - r, int(math.floor(cy)) + r + 2)
                    gx, gy = np.meshgrid(xs, ys)
                    ok = (gx >= 0) & (gx < W) & (gy >= 0) & (gy < H)
                    gx, gy = gx[ok], gy[ok]
                    rel = np.stack([gx - cx, gy - cy], axis=1)
                    along = rel @ tangent[k]
                    dist = rel @ inward[k]
                    inside_max = min(INSIDE_DEPTH_PX, 0.5 * width[k])
                    sel = (np.abs(along) <= ALONG_PX) & (dist <= inside_max) & (dist >= -OUTSIDE_DEPTH_PX)
                    for x, y, a, s in zip(gx[sel], gy[sel], np.abs(along[sel]), dist[sel]):
                        key = (int(y), int(x))
                        old = checked.get(key)
                        if old is None or a < old[0]:
                            checked[key] = (a, float(s), tol, float(ts[k]), float(P[k][2]), bound,
                                            float(min(s_arc[k], L - s_arc[k])))
            leg_z_margin = 2.0 * leg["radius"]
            bad = []  # (|s|, description) of the disagreeing pixels of this line
            for (y, x), (a, s, tol, tk, zk, bound, end_px) in checked.items():
                is_leg = int(mask[y, x]) == li
                agree = is_leg if s > 0 else not is_leg
                counted = abs(s) > tol
                if counted:
                    st.pixels += 1
                    if s > 0:
                        st.pixels_in += 1
                    else:
                        st.pixels_out += 1
                if agree:
                    st.agree += counted
                    continue
                where = (f"{frame_id} leg {li} line {line} pixel (x={x}, y={y}) at {s:+.3f} px "
                         f"({'inside' if s > 0 else 'outside'}), t={tk:.4f}: mask {int(mask[y, x])}")
                if s > 0:  # the leg is expected here: is a nearer part in front of it?
                    z = float(read_depth(depth_path)[y, x])
                    if 0.0 < z < zk - leg_z_margin:
                        if counted:
                            st.occluded_inside += 1
                            what = f"leg {int(mask[y, x])}" if mask[y, x] else "a non-leg part (joint, plate)"
                            st.occluders[what] = st.occluders.get(what, 0) + 1
                            st.occluded_end_px = max(st.occluded_end_px, end_px)
                            if len(st.occlusion_examples) < 8:
                                st.occlusion_examples.append(f"{where}, depth {z:.4f} m < leg {zk:.4f} m")
                        continue
                    where += f", depth {z:.4f} m (leg surface ~{zk:.4f} m)"
                    if z == 0.0:
                        where += ": nothing rendered at this pixel"
                st.band[distorted] = max(st.band[distorted], abs(s))
                if bound > 0.0:
                    st.band_ratio = max(st.band_ratio, abs(s) / bound)
                if counted:
                    st.disagree += 1
                    bad.append((abs(s), where))
            if bad:
                bad.sort()
                problems.add(f"(b) {frame_id} leg {li} line {line}: {len(bad)} of {len(checked)} pixel centres near the "
                             f"outline disagree with the mask, |distance| {bad[0][0]:.3f}..{bad[-1][0]:.3f} px; worst: "
                             f"{bad[-1][1]}")


def check_frame(root, entry, coco_by_image, st, problems, verbose):
    fid = entry["id"]
    t = load_json(os.path.join(root, entry["truth"]))
    if t.get("format") != "sgcal-truth":
        problems.add(f"{entry['truth']}: format {t.get('format')!r}, expected 'sgcal-truth'")
        return
    cam = t["camera"]
    W, H = cam["width"], cam["height"]
    K, d = cam["K"], cam["distortion"]
    mask = read_mask(os.path.join(root, entry["mask"]))
    if mask.shape != (H, W):
        problems.add(f"{entry['mask']}: {mask.shape[1]}x{mask.shape[0]}, truth camera {W}x{H}")
        return
    st.frames += 1
    st.distorted_frames += any(v != 0.0 for v in d)
    if int(mask.max()) > 6:
        problems.add(f"(a) {entry['mask']}: value {int(mask.max())} > 6")
    index = entry["index"]
    anns = {a["sgcal"]["leg"]: a for a in coco_by_image.get(index + 1, [])}
    for leg in t["legs"]:
        li = leg["index"]
        want = mask == li
        # (a) RLE, area, bbox
        try:
            got = rle_decode(leg["mask_rle"])
        except ValueError as e:
            problems.add(f"(a) {entry['truth']} legs[{li - 1}].mask_rle: {e}")
            continue
        st.legs_rle += 1
        if leg["mask_rle"]["size"] != [H, W]:
            problems.add(f"(a) {entry['truth']} legs[{li - 1}].mask_rle.size {leg['mask_rle']['size']}, expected [{H}, {W}]")
        elif not np.array_equal(got, want):
            problems.add(f"(a) {entry['truth']} legs[{li - 1}].mask_rle: {int(np.sum(got != want))} pixels differ from mask == {li}")
        area = int(want.sum())
        if leg["mask_area_px"] != area:
            problems.add(f"(a) {entry['truth']} legs[{li - 1}].mask_area_px {leg['mask_area_px']}, mask has {area}")
        if area:
            ys, xs = np.nonzero(want)
            bbox = [int(xs.min()), int(ys.min()), int(xs.max() - xs.min() + 1), int(ys.max() - ys.min() + 1)]
        else:
            bbox = None
        if leg["mask_bbox_px"] != bbox:
            problems.add(f"(a) {entry['truth']} legs[{li - 1}].mask_bbox_px {leg['mask_bbox_px']}, mask gives {bbox}")
        vf = leg.get("visible_fraction")
        if vf is not None and not leg["in_view"] and min(vf) == 1.0 and leg["status"] == "occluded":
            st.status_short.append(f"{fid} leg {li} ({max(leg['visible_length_px']):.1f} px)")
        if leg["in_view"] and area == 0:
            problems.add(f"(a) {entry['truth']} legs[{li - 1}]: in_view (status {leg['status']!r}, A at z = "
                         f"{leg['A_camera'][2]:.2f} m) but its mask is empty (mask pixels of any leg: "
                         f"{int(np.count_nonzero(mask))})")
        a = anns.get(li)
        if (a is not None) != (area > 0):
            problems.add(f"(a) coco.json: frame {fid} leg {li}: annotation {'present' if a else 'missing'} with mask area {area}")
        if a is not None:
            st.annotations += 1
            if a["id"] != index * 6 + li or a["category_id"] != 1 or a["iscrowd"] != 0:
                problems.add(f"(a) coco.json annotation {a['id']}: id/category/iscrowd, expected id {index * 6 + li}")
            if a["area"] != area or a["bbox"] != bbox:
                problems.add(f"(a) coco.json annotation {a['id']}: area {a['area']} bbox {a['bbox']}, mask gives {area} {bbox}")
            try:
                if not np.array_equal(rle_decode(a["segmentation"]), want):
                    problems.add(f"(a) coco.json annotation {a['id']}: segmentation differs from mask == {li}")
            except ValueError as e:
                problems.add(f"(a) coco.json annotation {a['id']}: segmentation: {e}")
            kp = list(leg["A_px"]) + list(leg["B_px"])
            if a["keypoints"] != kp:
                problems.add(f"(c) coco.json annotation {a['id']}: keypoints {a['keypoints']}, truth {kp}")
            if a["num_keypoints"] != sum(1 for v in (kp[2], kp[5]) if v > 0):
                problems.add(f"(c) coco.json annotation {a['id']}: num_keypoints {a['num_keypoints']}")
            for key in ("lines_px", "segments_px", "plucker_camera", "in_view"):
                if a["sgcal"][key] != leg[key]:
                    problems.add(f"(a) coco.json annotation {a['id']}: sgcal.{key} differs from the truth")
        # (c) keypoints
        for name, pname in (("A_camera", "A_px"), ("B_camera", "B_px")):
            P = np.asarray(leg[name], dtype=np.float64)
            kp = leg[pname]
            vis = kp[2]
            if vis not in (0, 1, 2):
                problems.add(f"(c) {entry['truth']} legs[{li - 1}].{pname}: visibility {vis!r}")
                continue
            st.keypoints += 1
            st.keypoint_vis[vis] += 1
            if P[2] <= 0:
                if vis != 0:
                    problems.add(f"(c) {entry['truth']} legs[{li - 1}].{pname}: behind the camera with visibility {vis}")
                continue
            uv = project(K, d, P)
            err = float(np.max(np.abs(uv - np.asarray(kp[:2]))))
            st.keypoint_err = max(st.keypoint_err, err)
            if not err <= KEYPOINT_TOL_PX:
                problems.add(f"(c) {entry['truth']} legs[{li - 1}].{pname}: {kp[:2]} vs projection {uv.tolist()} ({err:.3g} px)")
            inside = -0.5 <= uv[0] <= W - 0.5 and -0.5 <= uv[1] <= H - 0.5
            if inside != (vis > 0):
                problems.add(f"(c) {entry['truth']} legs[{li - 1}].{pname}: visibility {vis} at {uv.tolist()} in a {W}x{H} image")
        # Pluecker line, lines_px, visible segments
        A = np.asarray(leg["A_camera"]); u = np.asarray(leg["u_camera"])
        pl = leg["plucker_camera"]
        st.plucker_err = max(st.plucker_err, float(np.max(np.abs(np.cross(A, u) - np.asarray(pl["m"])))),
                             float(np.max(np.abs(u - np.asarray(pl["u"])))))
        if leg.get("h_camera") is not None:
            plat = t["platform"]
            ts = np.linspace(0.0, 1.0, 11)
            for line in (0, 1):
                l = np.asarray(leg["lines_px"][line])
                pin = project(K, d, outline_point(leg, plat, line, ts), distort=False)
                st.line_err = max(st.line_err, float(np.max(np.abs(pin @ l[:2] + l[2]))), abs(math.hypot(l[0], l[1]) - 1))
                if "visible_runs" in leg:
                    for (t0, t1), seg in zip(leg["visible_runs"][line], leg["visible_segments_px"][line]):
                        ends = project(K, d, outline_point(leg, plat, line, np.array([t0, t1])))
                        st.vseg_err = max(st.vseg_err, float(np.max(np.abs(ends - np.asarray(seg)))))
    # (b)
    check_outline(fid, t, mask, os.path.join(root, entry["depth"]), st, problems, verbose)
    return t


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("dataset")
    ap.add_argument("--max-frames", type=int, default=0, help="check only the first N frames (0: all)")
    ap.add_argument("--verbose", action="store_true", help="list every problem (default: the first 40)")
    args = ap.parse_args()
    root = args.dataset
    problems = Problems(limit=10 ** 9 if args.verbose else 40)
    st = Stats()
    mpath = os.path.join(root, "manifest.json")
    if not os.path.isfile(mpath):
        print(f"FAIL: {mpath}: missing (not an sgcal dataset)")
        return 1
    m = load_json(mpath)
    if m.get("format") != "sgcal-dataset" or m.get("kind") != "training":
        print(f"FAIL: {mpath}: format {m.get('format')!r} kind {m.get('kind')!r}, expected sgcal-dataset / training")
        return 1
    frames = m["frames"]
    if args.max_frames:
        frames = frames[:args.max_frames]
    # (d) checksums
    for n, e in enumerate(frames):
        t = load_json(os.path.join(root, e["truth"]))
        for role in ("image", "mask", "depth", "truth"):
            path = os.path.join(root, e[role])
            if not os.path.isfile(path):
                problems.add(f"(d) {e[role]}: missing")
                continue
            st.files += 1
            sha = sha256_file(path)
            if sha != e["sha256"][role]:
                problems.add(f"(d) {e[role]}: sha256 {sha[:12]}..., manifest frames[{n}].sha256.{role} {e['sha256'][role][:12]}...")
            if role != "truth" and t.get("files", {}).get(role) != sha:
                problems.add(f"(d) {e['truth']}: files.{role} does not match {e[role]}")
    for name, key in (("scene.yaml", "scene_sha256"), ("spec.yaml", "spec_sha256")):
        st.files += 1
        if sha256_file(os.path.join(root, name)) != m["run"][key]:
            problems.add(f"(d) {name}: does not match manifest run.{key}")
    # coco.json and splits.json
    coco = load_json(os.path.join(root, m.get("coco", "coco.json")))
    coco_by_image = {}
    for a in coco["annotations"]:
        coco_by_image.setdefault(a["image_id"], []).append(a)
    images = {im["id"]: im for im in coco["images"]}
    if len(images) != len(m["frames"]):
        problems.add(f"(a) coco.json: {len(images)} images, manifest {len(m['frames'])} frames")
    splits = load_json(os.path.join(root, m.get("splits", "splits.json")))
    split_of = {i: s for s in ("train", "val", "test") for i in splits[s]}
    if sorted(split_of) != sorted(e["id"] for e in m["frames"]) or \
            sum(len(splits[s]) for s in ("train", "val", "test")) != len(m["frames"]):
        problems.add("splits.json: the ids are not a partition of the manifest's frames")
    for e in frames:
        im = images.get(e["index"] + 1)
        if im is None or im["file_name"] != e["image"] or im["sgcal_id"] != e["id"] or im["split"] != e["split"]:
            problems.add(f"(a) coco.json: image {e['index'] + 1} does not describe frame {e['id']}")
        if split_of.get(e["id"]) != e["split"]:
            problems.add(f"splits.json: frame {e['id']} in {split_of.get(e['id'])!r}, manifest {e['split']!r}")
        try:
            t = check_frame(root, e, coco_by_image, st, problems, args.verbose)
        except (OSError, ValueError, KeyError, TypeError, IndexError) as ex:
            problems.add(f"frame {e.get('id')}: cannot be checked: {type(ex).__name__}: {ex}")
            continue
        if t is not None and im is not None and (im["width"], im["height"]) != (t["camera"]["width"], t["camera"]["height"]):
            problems.add(f"(a) coco.json: image {im['id']} size {im['width']}x{im['height']}")

    frac = st.agree / st.pixels if st.pixels else float("nan")
    print(f"dataset {root}: {st.frames} frames ({st.distorted_frames} distorted), {st.files} files hashed")
    print(f"(a) RLE: {st.legs_rle} leg masks decoded, {st.annotations} coco annotations checked")
    print(f"(b) outline: {st.legs_outline} in_view legs, {st.runs} visible runs, {st.samples} samples, "
          f"{st.pixels} pixel centres checked beyond the tolerance ({st.pixels_in} inside, {st.pixels_out} outside; "
          f"tolerance {st.tol_max:.3f} px on every frame)")
    print(f"    agree: {st.agree}/{st.pixels} = {frac:.6f}; inside pixels covered by a nearer part (depth): "
          f"{st.occluded_inside}; disagreeing: {st.disagree}")
    print(f"    mask boundary offset from the analytic outline (largest |distance| of a disagreeing pixel centre, "
          f"any distance): undistorted frames {st.band[False]:.4f} px, distorted frames {st.band[True]:.4f} px "
          f"({st.band_ratio:.3f} of the nearest-neighbour resampling bound)")
    if st.runs_fallback:
        print(f"    note: {st.runs_fallback} outline lines had no visible_runs; the fractions were recovered from "
              f"visible_segments_px")
    if st.occluders:
        print("    nearer parts over the inside pixels: " + ", ".join(f"{k}: {v}" for k, v in sorted(st.occluders.items())) +
              f"; all within {st.occluded_end_px:.2f} px (along the outline) of the end of their visible run")
    for ex in st.occlusion_examples[:4]:
        print(f"    occluded inside: {ex}")
    print(f"(c) keypoints: {st.keypoints} checked, max |projection - A_px/B_px| {st.keypoint_err:.3g} px; "
          f"visibility counts {st.keypoint_vis}; max |l . undistorted outline| {st.line_err:.3g} px; "
          f"max |visible_segments_px - projected visible_runs| {st.vseg_err:.3g} px; max Pluecker error {st.plucker_err:.3g}")
    n_in_image = st.keypoint_vis[1] + st.keypoint_vis[2]
    if n_in_image and st.keypoint_vis[2] == 0:
        print(f"    warning: none of the {n_in_image} keypoints in the image is marked visible (2): every joint centre "
              f"lies inside its own joint ball, which the visibility test counts as another part "
              f"(pipeline/training_dataset.cc Keypoint / HiddenByOtherPart)")
    if st.status_short:
        print(f"    warning: {len(st.status_short)} legs are not in_view only for being short (visible_fraction 1, 1) "
              f"but have status 'occluded' (render/ground_truth.cc status): {', '.join(st.status_short[:5])}")
    print(f"(d) sha256: {st.files} files")
    if problems:
        print(f"FAIL: {problems.count} problems")
        for p in problems.items:
            print("  " + p)
        if problems.count > len(problems.items):
            print(f"  ... and {problems.count - len(problems.items)} more")
        return 1
    print("PASS")
    return 0


if __name__ == "__main__":
    try:
        sys.exit(main())
    except (OSError, ValueError, KeyError, TypeError, IndexError) as ex:
        print(f"FAIL: {type(ex).__name__}: {ex}")
        sys.exit(1)
