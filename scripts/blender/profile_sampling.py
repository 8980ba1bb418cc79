"""Shared by check_geometry.py and compare_profiles.py: bilinear sampling of a
grey image at sub-pixel points (pixel centres at integer coordinates, as
sgcal's K), and the oriented outlines of a truth file's fully visible legs."""
import numpy as np


def bilinear(img, u, v):
    h, w = img.shape
    u0 = np.clip(np.floor(u).astype(int), 0, w - 2)
    v0 = np.clip(np.floor(v).astype(int), 0, h - 2)
    fu, fv = u - u0, v - v0
    return ((1 - fu) * (1 - fv) * img[v0, u0] + fu * (1 - fv) * img[v0, u0 + 1] +
            (1 - fu) * fv * img[v0 + 1, u0] + fu * fv * img[v0 + 1, u0 + 1])


def visible_outlines(truth):
    """(line (a, b, c), segment [[u0, v0], [u1, v1]], n pointing out of the leg) of every outline of the
    truth's legs that are `ok` and fully visible."""
    out = []
    for leg in truth["legs"]:
        if leg["status"] != "ok" or min(leg["visible_fraction"]) < 1.0:
            continue
        lines = np.array(leg["lines_px"], dtype=np.float64)
        segs = np.array(leg["segments_px"], dtype=np.float64)
        for i in range(2):
            l = lines[i]
            n = l[:2] / np.linalg.norm(l[:2])
            other = 0.5 * (segs[1 - i][0] + segs[1 - i][1])
            if np.dot(l[:2], other) + l[2] > 0:  # n away from the other outline
                n = -n
            out.append((l, segs[i], n))
    return out
