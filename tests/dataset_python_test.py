#!/usr/bin/python3
"""Test of python/sgcal_data on a freshly generated dataset.

    /usr/bin/python3 tests/dataset_python_test.py SGCAL_BINARY WORKDIR

Generates 8 frames at 320x240 (4 samples per pixel, distortion probability 0.5, 8- and 12-bit sensors) into
WORKDIR/ds, then checks the numpy reader (SgcalDataset and the helpers) and the PyTorch wrapper, through
torch.utils.data.DataLoader(batch_size=2, num_workers=2), against the truth JSON files read here with
`json` and the images and masks read here with Pillow. Exit status 0 on success.
"""

import json
import math
import os
import shutil
import subprocess
import sys

import numpy as np
from PIL import Image

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(HERE, "..", "python"))

SEED = 3  # 8 frames with this spec: 4 distorted, 8- and 12-bit images, all three splits
COUNT = 8
SPEC = """\
cameras: {width: 320, height: 240, distortion_probability: 0.5}
render: {samples_per_pixel: 4}
sensor: {bits: [8, 12]}
"""

checks = 0


def check(cond, what):
    global checks
    checks += 1
    if not cond:
        raise AssertionError(what)


def expect_error(fn, words, what):
    try:
        fn()
    except ValueError as e:
        msg = str(e)
        for w in words:
            check(w in msg, f"{what}: message {msg!r} should name {w!r}")
        return msg
    raise AssertionError(f"{what}: expected ValueError")


def nan_equal(a, b):
    a, b = np.asarray(a, dtype=np.float64), np.asarray(b, dtype=np.float64)
    return a.shape == b.shape and bool(np.all((a == b) | (np.isnan(a) & np.isnan(b))))


def null_to_nan(v, shape):
    return np.full(shape, np.nan) if v is None else np.asarray(v, dtype=np.float64).reshape(shape)


def pillow_pixels(path):
    with Image.open(path) as im:
        return np.array(im).astype(np.int64)


def main():
    if len(sys.argv) != 3:
        print(__doc__)
        return 2
    binary, work = sys.argv[1], sys.argv[2]
    os.makedirs(work, exist_ok=True)
    root = os.path.join(work, "ds")
    if os.path.exists(root):
        shutil.rmtree(root)
    spec_path = os.path.join(work, "python_test_spec.yaml")
    with open(spec_path, "w") as f:
        f.write(SPEC)
    cmd = [binary, "-q", "dataset", "--count", str(COUNT), "--out", root, "--seed", str(SEED), "--randomize", spec_path]
    try:
        r = subprocess.run(cmd, capture_output=True, text=True)
    except OSError as e:
        print(f"FAIL: cannot run {binary}: {e}")
        return 1
    if r.returncode != 0:
        print(f"FAIL: {' '.join(cmd)} exited {r.returncode}\n{r.stdout}{r.stderr}")
        return 1
    print(f"generated: {' '.join(cmd)}")

    import sgcal_data
    from sgcal_data import SgcalDataset, decode_rle, outline_points, project, verify_checksums

    # The truth as written, read independently.
    with open(os.path.join(root, "manifest.json")) as f:
        manifest = json.load(f)
    with open(os.path.join(root, "splits.json")) as f:
        splits = json.load(f)
    entries = manifest["frames"]
    truths = []
    for e in entries:
        with open(os.path.join(root, e["truth"])) as f:
            truths.append(json.load(f))
    distorted = [t["id"] for t in truths if any(v != 0.0 for v in t["camera"]["distortion"])]
    bits = sorted({t["image"]["bits"] for t in truths})
    in_view = sum(leg["in_view"] for t in truths for leg in t["legs"])
    check(len(distorted) >= 1, "at least one distorted frame (pick another SEED)")
    check(in_view >= 1, "at least one in_view leg")

    # --- numpy reader ---
    ds = SgcalDataset(root, load_depth=True)
    check(len(ds) == COUNT, f"len {len(ds)}")
    check(ds.ids == [e["id"] for e in entries], "ids in manifest order")
    for name in ("train", "val", "test"):
        check(SgcalDataset(root, split=name).ids == splits[name], f"split {name} as in splits.json")
    check(SgcalDataset(root, split=["val", "test"]).ids == [i for i in ds.ids if i in splits["val"] + splits["test"]],
          "split list")
    max_kp_proj = 0.0
    max_outline = 0.0
    rle_legs = 0
    n_runs = 0
    n_depth = 0
    for n, (e, t) in enumerate(zip(entries, truths)):
        f = ds[n]
        check(f["id"] == e["id"] == t["id"] and f.index == e["index"] and f.split == e["split"], f"frame {n} id/index/split")
        cam = t["camera"]
        check(np.array_equal(f.K, np.asarray(cam["K"])) and np.array_equal(f.distortion, np.asarray(cam["distortion"])),
              f"{e['id']}: K, distortion")
        img = pillow_pixels(os.path.join(root, e["image"]))
        check(f.image.shape == (cam["height"], cam["width"]), f"{e['id']}: image shape")
        check(f.image.dtype == (np.uint8 if t["image"]["bits"] <= 8 else np.uint16), f"{e['id']}: image dtype {f.image.dtype}")
        check(np.array_equal(f.image.astype(np.int64), img), f"{e['id']}: image pixels equal Pillow's")
        check(f.bits == t["image"]["bits"] and int(f.image.max()) <= (1 << f.bits) - 1, f"{e['id']}: bits")
        mask = pillow_pixels(os.path.join(root, e["mask"]))
        check(f.mask.dtype == np.uint8 and np.array_equal(f.mask.astype(np.int64), mask), f"{e['id']}: mask")
        check(f.depth is not None and f.depth.dtype == np.float32 and f.depth.shape == mask.shape, f"{e['id']}: depth")
        check(bool(np.all((f.depth > 0) | (f.depth == 0))) and bool(np.all(f.depth[mask > 0] > 0)),
              f"{e['id']}: depth > 0 wherever a leg is")
        check(np.array_equal(f.depth, read_exr_here(os.path.join(root, e["depth"]))), f"{e['id']}: depth equals OpenImageIO's")
        n_depth += 1
        legs = t["legs"]
        check(np.array_equal(f.keypoints, np.array([[l["A_px"], l["B_px"]] for l in legs], dtype=np.float64)),
              f"{e['id']}: keypoints")
        check(nan_equal(f.lines_px, np.stack([null_to_nan(l["lines_px"], (2, 3)) for l in legs])), f"{e['id']}: lines_px")
        check(nan_equal(f.segments_px, np.stack([null_to_nan(l["segments_px"], (2, 2, 2)) for l in legs])),
              f"{e['id']}: segments_px")
        check(np.array_equal(f.axis_u, np.array([l["plucker_camera"]["u"] for l in legs])), f"{e['id']}: axis_u")
        check(np.array_equal(f.axis_m, np.array([l["plucker_camera"]["m"] for l in legs])), f"{e['id']}: axis_m")
        check(np.array_equal(f.in_view, np.array([l["in_view"] for l in legs])), f"{e['id']}: in_view")
        check(np.array_equal(f.T_camera_base, np.asarray(t["T_camera_base"])) and
              np.array_equal(f.T_base_effector, np.asarray(t["T_base_effector"])), f"{e['id']}: transforms")
        check(f.truth == t, f"{e['id']}: truth dict")
        # helpers
        for l in legs:
            got = decode_rle(l["mask_rle"])
            check(got.dtype == bool and np.array_equal(got, mask == l["index"]), f"{e['id']} leg {l['index']}: decode_rle")
            rle_legs += 1
            for P, kp in ((l["A_camera"], l["A_px"]), (l["B_camera"], l["B_px"])):
                uv = project(cam["K"], cam["distortion"], P)
                max_kp_proj = max(max_kp_proj, float(np.max(np.abs(uv - np.asarray(kp[:2])))))
            if l["h_camera"] is not None:
                # undistorted outline on lines_px; distorted visible run ends on visible_segments_px
                for line in (0, 1):
                    P = outline_points(l, t["platform"], line, np.linspace(0, 1, 5))
                    pin = project(cam["K"], None, P)
                    ln = np.asarray(l["lines_px"][line])
                    max_outline = max(max_outline, float(np.max(np.abs(pin @ ln[:2] + ln[2]))))
                    for run, seg in zip(l.get("visible_runs", [[], []])[line], l["visible_segments_px"][line]):
                        ends = project(cam["K"], cam["distortion"], outline_points(l, t["platform"], line, np.asarray(run)))
                        max_outline = max(max_outline, float(np.max(np.abs(ends - np.asarray(seg)))))
                        n_runs += 1
    check(max_kp_proj <= 1e-6, f"project(A/B_camera) vs A_px/B_px: {max_kp_proj} px")
    check(max_outline <= 1e-6, f"outline_points vs lines_px / visible_segments_px: {max_outline} px")
    check(ds[-1]["id"] == entries[-1]["id"] and ds[entries[2]["id"]]["index"] == 2, "negative and id indexing")
    check(sum(1 for _ in ds) == COUNT, "iteration")
    # compressed COCO RLE strings decode too (encoded here from an uncompressed one, pycocotools' scheme)
    l0 = max((l for t in truths for l in t["legs"]), key=lambda l: l["mask_area_px"])
    check(np.array_equal(decode_rle({"size": l0["mask_rle"]["size"], "counts": compress_counts(l0["mask_rle"]["counts"])}),
                         decode_rle(l0["mask_rle"])), "decode_rle of a compressed string")

    # --- checksums ---
    check(verify_checksums(root) == [], "verify_checksums on the fresh dataset")
    bad = os.path.join(work, "ds_damaged")
    if os.path.exists(bad):
        shutil.rmtree(bad)
    shutil.copytree(root, bad)
    victim = os.path.join(bad, entries[1]["mask"])
    with open(victim, "r+b") as f:
        f.seek(-20, os.SEEK_END)
        b = f.read(1)
        f.seek(-20, os.SEEK_END)
        f.write(bytes([b[0] ^ 0xFF]))
    problems = verify_checksums(bad)
    check(len(problems) == 1 and entries[1]["mask"] in problems[0], f"verify_checksums on a damaged copy: {problems}")

    # --- clear errors ---
    expect_error(lambda: SgcalDataset(os.path.join(work, "no_such_folder")), ["no_such_folder"], "missing folder")
    empty = os.path.join(work, "not_a_dataset")
    if os.path.exists(empty):
        shutil.rmtree(empty)
    os.makedirs(empty)
    expect_error(lambda: SgcalDataset(empty), ["manifest.json", "not an sgcal dataset"], "folder without a manifest")
    with open(os.path.join(empty, "manifest.json"), "w") as f:
        json.dump({"format": "something-else", "version": 1}, f)
    expect_error(lambda: SgcalDataset(empty), ["manifest.json", "'format'", "sgcal-dataset"], "foreign manifest")
    with open(os.path.join(empty, "manifest.json"), "w") as f:
        f.write("{ not json")
    expect_error(lambda: SgcalDataset(empty), ["manifest.json", "JSON"], "broken manifest")
    with open(os.path.join(bad, entries[2]["truth"]), "w") as f:
        json.dump(dict(truths[2], format="sgcal-frame"), f)
    expect_error(lambda: SgcalDataset(bad)[2], [entries[2]["truth"], "'format'", "sgcal-truth"], "truth of another format")
    t3 = json.loads(json.dumps(truths[3]))
    t3["camera"]["K"] = [[1, 0, 0], [0, 1, 0]]
    with open(os.path.join(bad, entries[3]["truth"]), "w") as f:
        json.dump(t3, f)
    expect_error(lambda: SgcalDataset(bad)[3], [entries[3]["truth"], "'K'"], "truth with a bad K")
    expect_error(lambda: SgcalDataset(root, split="training"), ["split", "training"], "unknown split")

    # --- PyTorch wrapper through a DataLoader with worker processes ---
    import torch
    import torch.utils.data
    from sgcal_data.torch import SgcalTorchDataset
    check(os.path.basename(os.path.dirname(torch.__file__)) == "torch" and hasattr(torch, "tensor"),
          "sgcal_data.torch does not shadow torch")
    loader = torch.utils.data.DataLoader(SgcalTorchDataset(root), batch_size=2, num_workers=2, shuffle=False)
    seen = []
    max_image_err = 0.0
    for batch in loader:
        B = len(batch["id"])
        check(batch["image"].shape == (B, 1, 240, 320) and batch["image"].dtype == torch.float32, "batch image")
        check(batch["mask"].shape == (B, 240, 320) and batch["mask"].dtype == torch.int64, "batch mask")
        check(batch["keypoints"].shape == (B, 6, 2, 3) and batch["lines_px"].shape == (B, 6, 2, 3), "batch geometry")
        check(batch["axis_u"].shape == (B, 6, 3) and batch["axis_m"].shape == (B, 6, 3), "batch axes")
        check(batch["in_view"].dtype == torch.bool and batch["in_view"].shape == (B, 6), "batch in_view")
        for b in range(B):
            n = int(batch["index"][b])
            e, t = entries[n], truths[n]
            seen.append(batch["id"][b])
            check(batch["id"][b] == e["id"] == t["id"], f"batch id {batch['id'][b]}")
            legs = t["legs"]
            check(torch.equal(batch["keypoints"][b], torch.tensor([[l["A_px"], l["B_px"]] for l in legs], dtype=torch.float64)),
                  f"{e['id']}: batch keypoints equal the truth")
            check(nan_equal(batch["lines_px"][b].numpy(), np.stack([null_to_nan(l["lines_px"], (2, 3)) for l in legs])),
                  f"{e['id']}: batch lines")
            check(np.array_equal(batch["axis_m"][b].numpy(), np.array([l["plucker_camera"]["m"] for l in legs])),
                  f"{e['id']}: batch axis_m")
            check(batch["in_view"][b].tolist() == [l["in_view"] for l in legs], f"{e['id']}: batch in_view")
            scale = (1 << t["image"]["bits"]) - 1
            check(int(batch["bits"][b]) == t["image"]["bits"], f"{e['id']}: batch bits")
            img = pillow_pixels(os.path.join(root, e["image"]))
            x = batch["image"][b, 0].double().numpy()
            check(float(x.min()) >= 0.0 and float(x.max()) <= 1.0, f"{e['id']}: image in [0, 1]")
            check(np.array_equal(np.rint(x * scale).astype(np.int64), img), f"{e['id']}: image * (2^bits - 1) = Pillow pixels")
            max_image_err = max(max_image_err, float(np.max(np.abs(x - img / scale))))
            check(np.array_equal(batch["mask"][b].numpy(), pillow_pixels(os.path.join(root, e["mask"]))), f"{e['id']}: batch mask")
            check(np.array_equal(batch["K"][b].numpy(), np.asarray(t["camera"]["K"])), f"{e['id']}: batch K")
    check(seen == [e["id"] for e in entries], f"the loader gave every frame once, in order: {seen}")
    check(max_image_err < 1e-6, f"image scaling error {max_image_err}")
    item = SgcalTorchDataset(root, split="val", load_depth=True, geometry_dtype=torch.float32)[0]
    check(item["depth"].shape == (1, 240, 320) and item["keypoints"].dtype == torch.float32, "depth and float32 geometry")

    print(f"sgcal_data {sgcal_data.__version__}: {len(ds)} frames ({len(distorted)} distorted: {', '.join(distorted)}; "
          f"bits {bits}; {in_view} in_view legs; splits train {len(splits['train'])} / val {len(splits['val'])} / "
          f"test {len(splits['test'])})")
    print(f"numpy reader: images, masks and {n_depth} depth maps equal to Pillow / OpenImageIO reads; keypoints, lines, "
          f"segments, Pluecker axes, in_view, K, transforms equal to the truth JSON")
    print(f"helpers: {rle_legs} RLE masks decode to mask == leg; max |project(A/B) - A_px/B_px| {max_kp_proj:.3g} px; "
          f"max outline error (lines_px, {n_runs} visible runs vs visible_segments_px) {max_outline:.3g} px; verify_checksums found the one damaged file")
    print(f"DataLoader(batch_size=2, num_workers=2): {len(seen)} frames in {math.ceil(len(seen) / 2)} batches equal the "
          f"truth; max |image - pixels / (2^bits - 1)| {max_image_err:.3g}")
    print(f"PASS ({checks} checks)")
    return 0


def read_exr_here(path):
    import OpenImageIO as oiio
    inp = oiio.ImageInput.open(path)
    a = inp.read_image(oiio.FLOAT)
    inp.close()
    return np.asarray(a, dtype=np.float32)[:, :, 0]


def compress_counts(counts):
    """pycocotools rleToString: counts as a LEB128-like string, deltas from counts[i-2] for i > 2."""
    out = []
    for i, c in enumerate(counts):
        x = c - counts[i - 2] if i > 2 else c
        more = True
        while more:
            ch = x & 0x1F
            x >>= 5
            more = not ((ch & 0x10) == 0 and x == 0 or (ch & 0x10) != 0 and x == -1)
            if more:
                ch |= 0x20
            out.append(chr(ch + 48))
    return "".join(out)


if __name__ == "__main__":
    try:
        sys.exit(main())
    except AssertionError as e:
        print(f"FAIL: {e} (after {checks} checks)")
        sys.exit(1)
