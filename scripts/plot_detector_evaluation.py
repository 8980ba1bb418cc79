#!/usr/bin/env python3
"""Plot of `sgcal evaluate-detector`: error against image noise per detector, log scale, with the Cramer-Rao bound.

Usage: plot_detector_evaluation.py detector_evaluation.csv out.png
"""
import csv
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def main(csv_path, png_path):
    rows = list(csv.DictReader(open(csv_path)))
    fig, axes = plt.subplots(1, 2, figsize=(11, 4.2))
    for ax, metric, unit in ((axes[0], "offset_px", "px"), (axes[1], "angle_rad", "rad")):
        detectors = sorted({r["detector"] for r in rows if r["metric"] == metric})
        for det in detectors:
            sel = sorted((float(r["noise_dn"]), float(r["std"]), float(r["bias"]), float(r["crlb"]))
                         for r in rows if r["metric"] == metric and r["detector"] == det)
            if not sel:
                continue
            x = [s[0] for s in sel]
            ax.loglog(x, [s[1] for s in sel], "o-", label=f"{det}: std")
            ax.loglog(x, [max(s[2], 1e-9) for s in sel], "x:", label=f"{det}: bias")
        crlb = sorted({(float(r["noise_dn"]), float(r["crlb"])) for r in rows if r["metric"] == metric})
        if crlb:
            ax.loglog([c[0] for c in crlb], [c[1] for c in crlb], "k--", label="Cramer-Rao bound")
        ax.set_xlabel("image noise (DN rms)")
        ax.set_ylabel(f"line {metric.split('_')[0]} error ({unit})")
        ax.grid(True, which="both", alpha=0.3)
        ax.legend(fontsize=7)
    fig.suptitle("sgcal evaluate-detector: outline line errors against the exact truth")
    fig.tight_layout()
    fig.savefig(png_path, dpi=110)


if __name__ == "__main__":
    main(sys.argv[1], sys.argv[2])
