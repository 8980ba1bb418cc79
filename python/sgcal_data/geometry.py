"""Camera geometry and mask helpers of sgcal datasets (numpy only).

Conventions (docs/conventions.md of sgcal): camera frame x right, y down, z
forward; pixel (0, 0) is the centre of the top-left pixel; OpenCV distortion
(k1, k2, p1, p2, k3) is applied to the normalised coordinates before K.
"""

import numpy as np

__all__ = ["project", "outline_points", "outline_pixels", "decode_rle", "encode_rle"]


def project(K, distortion, P_camera):
    """Pixels [u, v] of camera-frame points P_camera (..., 3), OpenCV distortion included.

    K is 3x3 (fx, fy, cx, cy are used; skew K[0][1] too), distortion is (k1, k2, p1, p2, k3)
    or None. Points with z <= 0 give NaN. Returns an array of shape (..., 2).
    """
    K = np.asarray(K, dtype=np.float64)
    if K.shape != (3, 3):
        raise ValueError(f"project: K: expected a 3x3 matrix, got shape {K.shape}")
    P = np.asarray(P_camera, dtype=np.float64)
    if P.shape[-1] != 3:
        raise ValueError(f"project: P_camera: expected (..., 3), got shape {P.shape}")
    z = P[..., 2]
    with np.errstate(divide="ignore", invalid="ignore"):
        x = np.where(z > 0, P[..., 0] / z, np.nan)
        y = np.where(z > 0, P[..., 1] / z, np.nan)
    if distortion is not None:
        d = np.asarray(distortion, dtype=np.float64).reshape(-1)
        if d.size not in (4, 5):
            raise ValueError(f"project: distortion: expected (k1, k2, p1, p2[, k3]), got {d.size} values")
        k1, k2, p1, p2 = d[:4]
        k3 = d[4] if d.size == 5 else 0.0
        if np.any(d != 0.0):
            r2 = x * x + y * y
            radial = 1.0 + r2 * (k1 + r2 * (k2 + r2 * k3))
            xd = x * radial + 2.0 * p1 * x * y + p2 * (r2 + 2.0 * x * x)
            yd = y * radial + p1 * (r2 + 2.0 * y * y) + 2.0 * p2 * x * y
            x, y = xd, yd
    u = K[0, 0] * x + K[0, 1] * y + K[0, 2]
    v = K[1, 1] * y + K[1, 2]
    return np.stack([u, v], axis=-1)


_EPS = (+1.0, -1.0)


def outline_points(truth_leg, platform, line, t):
    """Camera-frame points of outline line `line` (0 or 1) of a leg at fractions t of the observed section.

    truth_leg is one entry of truth["legs"], platform is truth["platform"]:
        P = A_camera + (s0 + t (s1 - s0)) u_camera - eps_line * radius * h_camera[line],
    eps = (+1, -1), s0 = platform["section_start"], s1 = platform["section_end"]; t = 0 is the start of the
    observed section and t = 1 its end. Returns (N, 3) for an array t, (3,) for a scalar.
    Raises ValueError for a leg without an outline (h_camera null: camera inside the cylinder or the section
    not in front of the camera).
    """
    if line not in (0, 1):
        raise ValueError(f"outline_points: line: expected 0 or 1, got {line!r}")
    h = truth_leg.get("h_camera")
    if h is None:
        raise ValueError(f"outline_points: leg {truth_leg.get('index')}: field 'h_camera' is null (no outline)")
    A = np.asarray(truth_leg["A_camera"], dtype=np.float64)
    u = np.asarray(truth_leg["u_camera"], dtype=np.float64)
    hi = np.asarray(h[line], dtype=np.float64)
    R = float(truth_leg.get("radius", platform.get("leg_radius")))
    s0, s1 = float(platform["section_start"]), float(platform["section_end"])
    tt = np.asarray(t, dtype=np.float64)
    s = s0 + tt[..., None] * (s1 - s0)
    return A + s * u - _EPS[line] * R * hi


def outline_pixels(truth, leg, line, t):
    """Pixels (distortion included) of outline line `line` of leg `leg` (1..6) of a parsed truth dict."""
    cam = truth["camera"]
    return project(cam["K"], cam["distortion"], outline_points(truth["legs"][leg - 1], truth["platform"], line, t))


def _counts_from_string(s):
    """COCO's compressed RLE string (pycocotools rleFrString) to a list of counts."""
    counts = []
    p = 0
    n = len(s)
    while p < n:
        x = 0
        k = 0
        more = True
        while more:
            if p >= n:
                raise ValueError("decode_rle: counts: truncated compressed RLE string")
            c = ord(s[p]) - 48
            x |= (c & 0x1F) << (5 * k)
            more = bool(c & 0x20)
            p += 1
            k += 1
            if not more and (c & 0x10):
                x |= -1 << (5 * k)
        if len(counts) > 2:
            x += counts[-2]
        counts.append(x)
    return counts


def decode_rle(rle):
    """Boolean mask (height x width) of a COCO RLE {"size": [h, w], "counts": ...}.

    counts is either the uncompressed list (alternating runs of 0 and 1 over the pixels in column-major
    order, starting with a run of 0s) or COCO's compressed string.
    """
    if not isinstance(rle, dict) or "size" not in rle or "counts" not in rle:
        raise ValueError("decode_rle: expected a dict with 'size' and 'counts'")
    h, w = (int(v) for v in rle["size"])
    counts = rle["counts"]
    if isinstance(counts, (bytes, str)):
        counts = _counts_from_string(counts.decode("ascii") if isinstance(counts, bytes) else counts)
    counts = np.asarray(counts, dtype=np.int64)
    if counts.ndim != 1 or np.any(counts < 0):
        raise ValueError("decode_rle: counts: expected non-negative run lengths")
    total = int(counts.sum())
    if total != h * w:
        raise ValueError(f"decode_rle: counts: runs cover {total} pixels, size {h}x{w} has {h * w}")
    values = (np.arange(counts.size) % 2).astype(bool)
    flat = np.repeat(values, counts)
    return flat.reshape(w, h).T  # column-major


def encode_rle(mask):
    """Uncompressed COCO RLE of a boolean mask (the inverse of decode_rle for list counts)."""
    m = np.asarray(mask, dtype=bool)
    if m.ndim != 2:
        raise ValueError("encode_rle: expected a 2-D mask")
    flat = m.T.reshape(-1).astype(np.int8)
    change = np.flatnonzero(np.diff(flat)) + 1
    bounds = np.concatenate([[0], change, [flat.size]])
    runs = np.diff(bounds).tolist()
    if flat.size and flat[0] == 1:
        runs = [0] + runs
    return {"size": [int(m.shape[0]), int(m.shape[1])], "counts": [int(r) for r in runs]}
