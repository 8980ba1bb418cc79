"""Reading `sgcal dataset` folders (manifest.json, images/, masks/, depth/, truth/)."""

import json
import os

import numpy as np

__all__ = ["SgcalDataset", "Frame", "read_manifest", "read_truth", "SPLITS"]

SPLITS = ("train", "val", "test")
_FRAME_FIELDS = ("id", "index", "split", "image", "truth", "mask", "depth")


class Frame(dict):
    """One frame: a dict whose keys can also be read as attributes (frame.image == frame["image"])."""

    def __getattr__(self, name):
        try:
            return self[name]
        except KeyError:
            raise AttributeError(name) from None

    def __dir__(self):
        return list(super().__dir__()) + list(self.keys())


def _fail(path, field, expected, got):
    return ValueError(f"{path}: field '{field}': expected {expected}, got {got}")


def _read_json(path, what):
    try:
        with open(path, "rb") as f:
            return json.loads(f.read().decode("utf-8"))
    except FileNotFoundError:
        raise ValueError(f"{path}: {what} is missing") from None
    except (UnicodeDecodeError, json.JSONDecodeError) as e:
        raise ValueError(f"{path}: not valid JSON ({e})") from None


def _check_format(path, doc, fmt, version=1):
    if not isinstance(doc, dict):
        raise ValueError(f"{path}: expected a JSON object (an {fmt} file), got {type(doc).__name__}")
    if doc.get("format") != fmt:
        raise _fail(path, "format", json.dumps(fmt), json.dumps(doc.get("format")))
    if doc.get("version") != version:
        raise _fail(path, "version", version, json.dumps(doc.get("version")))


def read_manifest(root):
    """The parsed and checked manifest.json of a dataset folder (ValueError naming the file and field)."""
    root = os.fspath(root)
    if not os.path.isdir(root):
        raise ValueError(f"{root}: not a folder (expected an sgcal dataset folder)")
    path = os.path.join(root, "manifest.json")
    if not os.path.exists(path):
        hint = ""
        if os.path.exists(os.path.join(root, ".sgcal-dataset-run.json")):
            hint = " (it holds an unfinished `sgcal dataset` run: run its command again to finish it)"
        raise ValueError(f"{path}: missing: {root} is not an sgcal dataset{hint}")
    m = _read_json(path, "the dataset manifest")
    _check_format(path, m, "sgcal-dataset")
    if m.get("kind") != "training":
        raise _fail(path, "kind", '"training"', json.dumps(m.get("kind")))
    frames = m.get("frames")
    if not isinstance(frames, list):
        raise _fail(path, "frames", "a list of frames", type(frames).__name__)
    for n, e in enumerate(frames):
        if not isinstance(e, dict):
            raise _fail(path, f"frames[{n}]", "an object", type(e).__name__)
        for key in _FRAME_FIELDS:
            if key not in e:
                raise _fail(path, f"frames[{n}].{key}", "a value", "nothing")
        if e["split"] not in SPLITS:
            raise _fail(path, f"frames[{n}].split", "train, val or test", json.dumps(e["split"]))
    return m


def _matrix(path, doc, field, shape):
    try:
        a = np.asarray(doc[field], dtype=np.float64)
    except (KeyError, TypeError, ValueError):
        raise _fail(path, field, f"a {shape[0]}x{shape[1]} matrix" if len(shape) == 2 else f"{shape} numbers",
                    json.dumps(doc.get(field))[:60]) from None
    if a.shape != shape:
        raise _fail(path, field, f"shape {shape}", f"shape {a.shape}")
    return a


def read_truth(path):
    """The parsed truth JSON of one frame ("format": "sgcal-truth"), checked for the fields this module reads."""
    t = _read_json(path, "the truth file")
    _check_format(path, t, "sgcal-truth")
    cam = t.get("camera")
    if not isinstance(cam, dict):
        raise _fail(path, "camera", "an object", json.dumps(cam))
    _matrix(path, cam, "K", (3, 3))
    _matrix(path, cam, "distortion", (5,))
    for key in ("width", "height"):
        if not isinstance(cam.get(key), int) or cam[key] < 1:
            raise _fail(path, f"camera.{key}", "a positive integer", json.dumps(cam.get(key)))
    _matrix(path, t, "T_camera_base", (4, 4))
    _matrix(path, t, "T_base_effector", (4, 4))
    legs = t.get("legs")
    if not isinstance(legs, list) or len(legs) != 6:
        raise _fail(path, "legs", "6 legs", json.dumps(legs)[:60])
    for j, leg in enumerate(legs):
        if not isinstance(leg, dict) or leg.get("index") != j + 1:
            raise _fail(path, f"legs[{j}].index", j + 1, json.dumps(leg.get("index") if isinstance(leg, dict) else leg))
        for key in ("A_camera", "B_camera", "u_camera", "A_px", "B_px", "plucker_camera", "in_view"):
            if key not in leg:
                raise _fail(path, f"legs[{j}].{key}", "a value", "nothing")
    img = t.get("image")
    bits = img.get("bits") if isinstance(img, dict) else None
    if not isinstance(bits, int) or isinstance(bits, bool) or not 1 <= bits <= 16:
        raise _fail(path, "image.bits", "1..16", json.dumps(img.get("bits") if isinstance(img, dict) else img))
    if not isinstance(t.get("platform"), dict):
        raise _fail(path, "platform", "an object", json.dumps(t.get("platform")))
    return t


def read_png(path, bits=None, what="image"):
    """A grey PNG as uint8 (8-bit files) or uint16 (16-bit files), HxW; `bits` checks the value range."""
    from PIL import Image

    try:
        with Image.open(path) as im:
            im.load()
            mode = im.mode
            a = np.array(im)
    except FileNotFoundError:
        raise ValueError(f"{path}: {what} is missing") from None
    except OSError as e:
        raise ValueError(f"{path}: not a readable PNG ({e})") from None
    if mode == "L":
        a = a.astype(np.uint8, copy=False)
        stored = 8
    elif mode in ("I", "I;16", "I;16B", "I;16L", "I;16N"):
        if a.size and (a.min() < 0 or a.max() > 65535):
            raise ValueError(f"{path}: values outside 0..65535 in a 16-bit {what}")
        a = a.astype(np.uint16)
        stored = 16
    else:
        raise ValueError(f"{path}: expected a grey 8- or 16-bit PNG, got Pillow mode {mode}")
    if a.ndim != 2:
        raise ValueError(f"{path}: expected a single-channel image, got shape {a.shape}")
    if bits is not None:
        if (bits <= 8) != (stored == 8):
            raise ValueError(f"{path}: a {stored}-bit PNG, but its truth's 'image.bits' is {bits}")
        if a.size and int(a.max()) > (1 << bits) - 1:
            raise ValueError(f"{path}: value {int(a.max())} above 2^{bits} - 1 (truth 'image.bits' {bits})")
    return a


def read_exr(path):
    """A one-channel float EXR as float32 HxW (needs the OpenImageIO Python module)."""
    try:
        import OpenImageIO as oiio
    except ImportError as e:
        raise ImportError(f"{path}: reading depth needs the OpenImageIO Python module "
                          f"(Debian: python3-openimageio) ({e})") from None
    if not os.path.exists(path):
        raise ValueError(f"{path}: depth is missing")
    inp = oiio.ImageInput.open(path)
    if inp is None:
        raise ValueError(f"{path}: not a readable EXR ({oiio.geterror()})")
    try:
        a = inp.read_image(oiio.FLOAT)
    finally:
        inp.close()
    if a is None:
        raise ValueError(f"{path}: cannot read the pixels ({oiio.geterror()})")
    a = np.asarray(a, dtype=np.float32)
    if a.ndim == 3:
        if a.shape[2] != 1:
            raise ValueError(f"{path}: expected one channel, got {a.shape[2]}")
        a = a[:, :, 0]
    return a


def _nan_array(value, shape):
    if value is None:
        return np.full(shape, np.nan)
    a = np.asarray(value, dtype=np.float64)
    return a.reshape(shape)


def frame_from_truth(t, truth_path=None):
    """The geometry arrays of a Frame from a parsed truth dict (no pixels)."""
    legs = t["legs"]
    cam = t["camera"]
    f = Frame()
    f["id"] = t.get("id")
    f["width"], f["height"] = int(cam["width"]), int(cam["height"])
    f["camera"] = cam.get("name")
    f["K"] = np.asarray(cam["K"], dtype=np.float64)
    f["distortion"] = np.asarray(cam["distortion"], dtype=np.float64)
    f["bits"] = int(t["image"]["bits"])
    f["keypoints"] = np.array([[leg["A_px"], leg["B_px"]] for leg in legs], dtype=np.float64)
    f["lines_px"] = np.stack([_nan_array(leg.get("lines_px"), (2, 3)) for leg in legs])
    f["h_camera"] = np.stack([_nan_array(leg.get("h_camera"), (2, 3)) for leg in legs])
    f["segments_px"] = np.stack([_nan_array(leg.get("segments_px"), (2, 2, 2)) for leg in legs])
    f["visible_segments_px"] = [leg.get("visible_segments_px") for leg in legs]
    f["visible_runs"] = [leg.get("visible_runs") for leg in legs]
    f["axis_u"] = np.array([leg["plucker_camera"]["u"] for leg in legs], dtype=np.float64)
    f["axis_m"] = np.array([leg["plucker_camera"]["m"] for leg in legs], dtype=np.float64)
    f["A_camera"] = np.array([leg["A_camera"] for leg in legs], dtype=np.float64)
    f["B_camera"] = np.array([leg["B_camera"] for leg in legs], dtype=np.float64)
    f["radius"] = np.array([leg.get("radius", np.nan) for leg in legs], dtype=np.float64)
    f["in_view"] = np.array([bool(leg["in_view"]) for leg in legs], dtype=bool)
    f["status"] = [leg.get("status") for leg in legs]
    f["mask_area"] = np.array([leg.get("mask_area_px", 0) for leg in legs], dtype=np.int64)
    f["mask_bbox"] = np.stack([_nan_array(leg.get("mask_bbox_px"), (4,)) for leg in legs])
    f["T_camera_base"] = np.asarray(t["T_camera_base"], dtype=np.float64)
    f["T_base_effector"] = np.asarray(t["T_base_effector"], dtype=np.float64)
    f["encoder_readings"] = np.asarray(t.get("encoder_readings", [np.nan] * 6), dtype=np.float64)
    f["leg_lengths"] = np.asarray(t.get("leg_lengths", [np.nan] * 6), dtype=np.float64)
    f["truth"] = t
    return f


class SgcalDataset:
    """The frames of an `sgcal dataset` folder.

    SgcalDataset(root, split=None, load_depth=False, load_images=True):
      split: None (all frames), "train", "val", "test" or a list of these (the manifest's split per frame);
      load_depth: also read depth/ID.exr (float32 metres along camera z, 0 for background; needs OpenImageIO);
      load_images: False skips images and masks (truth geometry only).
    len(ds), ds[i] (int, negative ints, or a frame id string) and iteration give Frame dicts.
    """

    def __init__(self, root, split=None, load_depth=False, load_images=True):
        self.root = os.fspath(root)
        self.manifest = read_manifest(self.root)
        if split is None or split == "all":
            wanted = set(SPLITS)
        else:
            names = [split] if isinstance(split, str) else list(split)
            for s in names:
                if s not in SPLITS:
                    raise ValueError(f"split: expected None, 'train', 'val', 'test' or a list of these, got {s!r}")
            wanted = set(names)
        self.split = split
        self.load_depth = bool(load_depth)
        self.load_images = bool(load_images)
        self.entries = [e for e in self.manifest["frames"] if e["split"] in wanted]
        self._by_id = {e["id"]: n for n, e in enumerate(self.entries)}

    @property
    def ids(self):
        return [e["id"] for e in self.entries]

    def __len__(self):
        return len(self.entries)

    def __iter__(self):
        for n in range(len(self)):
            yield self[n]

    def __repr__(self):
        return f"SgcalDataset({self.root!r}, split={self.split!r}: {len(self)} frames)"

    def _position(self, key):
        if isinstance(key, str):
            if key not in self._by_id:
                raise KeyError(f"{self.root}: no frame with id {key!r} in this split")
            return self._by_id[key]
        n = int(key)
        if n < 0:
            n += len(self)
        if not 0 <= n < len(self):
            raise IndexError(f"frame {key} out of range (0..{len(self) - 1})")
        return n

    def path(self, key, role):
        """Absolute path of a frame's file: role is image, mask, depth or truth."""
        return os.path.join(self.root, self.entries[self._position(key)][role])

    def truth(self, key):
        return read_truth(self.path(key, "truth"))

    def __getitem__(self, key):
        if isinstance(key, slice):
            return [self[n] for n in range(*key.indices(len(self)))]
        n = self._position(key)
        e = self.entries[n]
        truth_path = os.path.join(self.root, e["truth"])
        t = read_truth(truth_path)
        if t.get("id") != e["id"]:
            raise _fail(truth_path, "id", json.dumps(e["id"]) + " (as in manifest.json)", json.dumps(t.get("id")))
        f = frame_from_truth(t, truth_path)
        f["index"] = int(e["index"])
        f["split"] = e["split"]
        f["position"] = n
        f["paths"] = {role: os.path.join(self.root, e[role]) for role in ("image", "mask", "depth", "truth")}
        size = (f["height"], f["width"])
        f["image"] = f["mask"] = f["depth"] = None
        if self.load_images:
            image = read_png(f["paths"]["image"], f["bits"], "image")
            mask = read_png(f["paths"]["mask"], 8, "mask")
            for name, a in (("image", image), ("mask", mask)):
                if a.shape != size:
                    raise ValueError(f"{f['paths'][name]}: {a.shape[1]}x{a.shape[0]} px, but its truth's camera "
                                     f"is {size[1]}x{size[0]}")
            if mask.size and int(mask.max()) > 6:
                raise ValueError(f"{f['paths']['mask']}: value {int(mask.max())}: expected leg indices 0..6")
            f["image"], f["mask"] = image, mask
        if self.load_depth:
            depth = read_exr(f["paths"]["depth"])
            if depth.shape != size:
                raise ValueError(f"{f['paths']['depth']}: {depth.shape[1]}x{depth.shape[0]} px, but its truth's "
                                 f"camera is {size[1]}x{size[0]}")
            f["depth"] = depth
        return f

    def coco(self):
        """The parsed coco.json."""
        return _read_json(os.path.join(self.root, self.manifest.get("coco", "coco.json")), "coco.json")

    def splits(self):
        """The parsed splits.json."""
        path = os.path.join(self.root, self.manifest.get("splits", "splits.json"))
        s = _read_json(path, "splits.json")
        _check_format(path, s, "sgcal-dataset-splits")
        return s
