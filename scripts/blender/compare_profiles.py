#!/usr/bin/env python3
"""compare_profiles.py SGCAL_DATASET CYCLES_DATASET [--plot FILE.png] [--json FILE.json]

The intensity across each outline on the same frames of two renderers:
profiles along the truth line's normal, from 6 px inside the leg to 6 px
outside (every 0.25 px, bilinear), at 20 places along the middle 60 % of
every fully visible outline, averaged per outline. For each outline the
difference of the two renderers' mean profiles, after removing each one's
background level (the mean over 3-6 px outside), is compared with the
outline's contrast in Cycles (|inside - outside| at 3 px): the mean absolute
difference over the 12 px, as a fraction of that contrast (issue 15's
measure: sgcal's photoreal within 5 % of Cycles'), and the same with each
renderer's profile over its own contrast (the shape alone, since the two
renderers' light and exposure scales are only matched approximately). Prints
the medians and quartiles over the outlines; --plot draws the median profiles of both and
their difference (matplotlib), --json writes the figures.
"""
import argparse
import json
import os
import sys

import numpy as np
import OpenImageIO as oiio

from profile_sampling import bilinear, visible_outlines


def load(ds, entry):
    buf = oiio.ImageBuf(os.path.join(ds, entry["image"]))
    px = buf.get_pixels(oiio.FLOAT)
    if px is None:
        sys.exit("compare_profiles.py: %s: cannot read %s" % (ds, entry["image"]))
    bits = 8 if buf.spec().format == oiio.UINT8 else 16
    return np.asarray(px, dtype=np.float64)[:, :, 0] * (255.0 if bits == 8 else 65535.0)


def main():
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("sgcal")
    p.add_argument("cycles")
    p.add_argument("--plot")
    p.add_argument("--json")
    a = p.parse_args()
    ms = json.load(open(os.path.join(a.sgcal, "manifest.json")))
    mc = json.load(open(os.path.join(a.cycles, "manifest.json")))
    by_id = {f["id"]: f for f in ms["frames"]}
    xs = np.arange(-6.0, 6.0 + 1e-9, 0.25)  # along n, negative inside the leg
    outside = (xs >= 3.0)
    at3_in, at3_out = np.argmin(np.abs(xs + 3.0)), np.argmin(np.abs(xs - 3.0))
    fractions, prof_s, prof_c, shapes, contrast_ratio = [], [], [], [], []
    for fc in mc["frames"]:
        fs = by_id.get(fc["id"])
        if fs is None:
            continue
        truth = json.load(open(os.path.join(a.cycles, fc["truth"])))
        img_s, img_c = load(a.sgcal, fs), load(a.cycles, fc)
        h, w = img_s.shape
        for l, seg, n in visible_outlines(truth):
            ps, pc = [], []
            for t in np.linspace(0.2, 0.8, 20):
                p0 = seg[0] + t * (seg[1] - seg[0])
                u, v = p0[0] + xs * n[0], p0[1] + xs * n[1]
                if u.min() < 1 or v.min() < 1 or u.max() > w - 2 or v.max() > h - 2:
                    continue
                ps.append(bilinear(img_s, u, v))
                pc.append(bilinear(img_c, u, v))
            if len(ps) < 10:
                continue
            s_mean, c_mean = np.mean(ps, 0), np.mean(pc, 0)
            s_mean -= s_mean[outside].mean()
            c_mean -= c_mean[outside].mean()
            contrast = abs(c_mean[at3_in] - c_mean[at3_out])
            if contrast < 1.0:
                continue
            fractions.append(np.mean(np.abs(s_mean - c_mean)) / contrast)
            contrast_s = abs(s_mean[at3_in] - s_mean[at3_out])
            if contrast_s >= 1.0:  # the shape alone: each profile over its own contrast
                shapes.append(np.mean(np.abs(s_mean / contrast_s - c_mean / contrast)))
                contrast_ratio.append(contrast_s / contrast)
            prof_s.append(s_mean / contrast)
            prof_c.append(c_mean / contrast)
    if not fractions:
        sys.exit("compare_profiles.py: no fully visible outline in common")
    f = np.array(fractions)
    q1, med, q3 = np.percentile(f, [25, 50, 75])
    print("%d outlines: mean |sgcal - Cycles| over +-6 px, as a fraction of the Cycles contrast: median %.3f "
          "(quartiles %.3f, %.3f)" % (len(f), med, q1, q3))
    sq1, smed, sq3 = np.percentile(shapes, [25, 50, 75])
    print("shape alone (each renderer's profile over its own contrast): median %.3f (quartiles %.3f, %.3f); "
          "contrast sgcal / Cycles: median %.2f" % (smed, sq1, sq3, np.median(contrast_ratio)))
    if a.json:
        with open(a.json, "w") as out:
            json.dump({"format": "sgcal-profile-comparison", "version": 1, "outlines": len(f), "median": med,
                       "quartiles": [q1, q3], "shape_median": smed, "shape_quartiles": [sq1, sq3],
                       "contrast_ratio_median": float(np.median(contrast_ratio)), "offsets_px": xs.tolist(),
                       "median_profile_sgcal": np.median(prof_s, 0).tolist(),
                       "median_profile_cycles": np.median(prof_c, 0).tolist()}, out, indent=2)
    if a.plot:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
        fig, ax = plt.subplots(figsize=(7, 4))
        ps_med, pc_med = np.median(prof_s, 0), np.median(prof_c, 0)
        ax.plot(xs, ps_med, label="sgcal (photoreal)")
        ax.plot(xs, pc_med, label="Blender Cycles")
        ax.plot(xs, ps_med - pc_med, "--", label="difference")
        ax.axvline(0.0, color="grey", lw=0.8)
        ax.set_xlabel("distance from the true outline, px (negative: inside the leg)")
        ax.set_ylabel("intensity - background, / Cycles contrast")
        ax.set_title("Median profile across %d outlines (median |diff| %.1f %% of contrast)" % (len(f), 100 * med))
        ax.legend()
        fig.tight_layout()
        fig.savefig(a.plot, dpi=120)


main()
