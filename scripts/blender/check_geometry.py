#!/usr/bin/env python3
"""check_geometry.py DATASET [--max-mean-px 0.01] [--max-rms-px 0.03]

Is the second renderer's geometry sgcal's? On a dataset rendered by
`render_dataset.py --flat` (pixel value = coverage of the observed leg
bodies, 16 bits), measures every fully visible outline's offset from the
truth's `lines_px` by intensity profiles across the analytic line, independent
of sgcal's vision/: along the line's normal n (pointing out of the leg), the
coverage c(x) of a straight edge at signed distance e from the analytic line
integrates to  int_{-a}^{a} c(x) dx = a + e  (the pixel box and the bilinear
interpolation both integrate to one), so e = int c - a, sampled every 0.02 px
with a = 3 px. Profiles at 40 places along the middle 80 % of each visible
segment; a profile that is not clean beyond 1.5 px of the line (another
leg or a cap near: c below 0.98 inside or above 0.02 outside) is left out,
and so is a line with fewer than 10 clean profiles. Prints the mean (outward
positive) and RMS offset per frame and overall; exit 1 beyond the bounds.
"""
import argparse
import json
import os
import sys

import numpy as np
import OpenImageIO as oiio

from profile_sampling import bilinear, visible_outlines


def main():
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("dataset")
    p.add_argument("--max-mean-px", type=float, default=0.01)
    p.add_argument("--max-rms-px", type=float, default=0.03)
    a = p.parse_args()
    manifest = json.load(open(os.path.join(a.dataset, "manifest.json")))
    if manifest.get("renderer", {}).get("shading") != "flat":
        sys.exit("check_geometry.py: %s: expected a dataset from render_dataset.py --flat" % a.dataset)
    half, step = 3.0, 0.02
    xs = np.arange(-half, half + 1e-9, step)  # along n: negative inside the leg
    all_offsets, line_means = [], []
    for entry in manifest["frames"]:
        truth = json.load(open(os.path.join(a.dataset, entry["truth"])))
        buf = oiio.ImageBuf(os.path.join(a.dataset, entry["image"]))
        img = np.asarray(buf.get_pixels(oiio.FLOAT), dtype=np.float64)[:, :, 0]
        h, w = img.shape
        offsets = []
        for l, seg, n in visible_outlines(truth):
            line_offsets = []
            for t in np.linspace(0.1, 0.9, 40):
                p0 = seg[0] + t * (seg[1] - seg[0])
                p0 = p0 - (np.dot(l[:2], p0) + l[2]) / np.dot(l[:2], l[:2]) * l[:2]  # onto the line exactly
                u, v = p0[0] + xs * n[0], p0[1] + xs * n[1]
                if u.min() < 1 or v.min() < 1 or u.max() > w - 2 or v.max() > h - 2:
                    continue
                c = bilinear(img, u, v)
                if c[xs <= -1.5].min() < 0.98 or c[xs >= 1.5].max() > 0.02:
                    continue
                integral = np.trapz(c, xs)
                line_offsets.append(integral - half)
            if len(line_offsets) >= 10:
                offsets += line_offsets
                line_means.append(np.mean(line_offsets))
        if offsets:
            o = np.array(offsets)
            print("%s: %d profiles, mean outward %+.4f px, RMS %.4f px" % (entry["id"], len(o), o.mean(), np.sqrt((o * o).mean())))
        all_offsets += offsets
    if not all_offsets:
        sys.exit("check_geometry.py: no clean profile in %s" % a.dataset)
    o = np.array(all_offsets)
    mean, rms = o.mean(), np.sqrt((o * o).mean())
    worst_line = np.abs(np.array(line_means)).max()
    print("all: %d profiles on %d lines, mean outward %+.4f px, RMS %.4f px, max %.4f px; worst line mean %.4f px"
          % (len(o), len(line_means), mean, rms, np.abs(o).max(), worst_line))
    if abs(mean) > a.max_mean_px or rms > a.max_rms_px:
        print("check_geometry.py: beyond the bounds (|mean| <= %g, RMS <= %g px)" % (a.max_mean_px, a.max_rms_px))
        sys.exit(1)


main()
