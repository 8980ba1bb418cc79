#!/usr/bin/python3
"""Figure 5 of Renaud et al. 2003: mean estimation errors |xi_id - xi_gt| (bars)
and the ground-truth values (line) of the thirty parameters.

usage: plot_figure5.py [--when-told] REPORT_OR_SIMULATION.json OUT.png
Reads an sgcal-report (sgcal run: one calibration) or an sgcal-simulation
(sgcal simulate: mean over the trials, one panel per reading of Table 1).
--when-told: load matplotlib, then wait for the line "go" on stdin before
reading the report (sgcal run starts the script before the report exists,
pipeline/plot.h); end of input without it: exit 0, nothing written.
"""
import json
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

NAMES = ("x_A2 y_A2 z_A2 x_A3 x_A4 y_A4 z_A4 x_A5 y_A5 x_A6 y_A6 z_A6 "
         "x_B2 y_B2 z_B2 x_B3 x_B4 y_B4 z_B4 x_B5 y_B5 x_B6 y_B6 z_B6 "
         "q0_1 q0_2 q0_3 q0_4 q0_5 q0_6").split()


def panel(ax, title, truth_m, error_m, before_m=None):
    x = range(len(NAMES))
    ax.bar(x, [e * 1e3 for e in error_m], color="tab:blue", label="mean |identified - truth| (mm)")
    if before_m is not None:
        ax.plot(x, [e * 1e3 for e in before_m], "o", color="tab:gray", ms=3, label="|a priori - truth| (mm)")
    ax.set_yscale("log")
    ax.set_ylabel("estimation error (mm)")
    ax.set_xticks(list(x))
    ax.set_xticklabels(NAMES, rotation=90, fontsize=7)
    ax.grid(True, axis="y", which="both", alpha=0.3)
    ax2 = ax.twinx()
    ax2.plot(x, [t * 1e3 for t in truth_m], "-", color="tab:red", lw=1.2, label="ground truth (mm)")
    ax2.set_ylabel("ground-truth value (mm)", color="tab:red")
    ax.set_title(title, fontsize=10)
    h1, l1 = ax.get_legend_handles_labels()
    h2, l2 = ax2.get_legend_handles_labels()
    ax.legend(h1 + h2, l1 + l2, fontsize=7, loc="upper left")


def main():
    args = sys.argv[1:]
    if args and args[0] == "--when-told":
        args = args[1:]
        if sys.stdin.readline().strip() != "go":
            return
    src, out = args[0], args[1]
    with open(src) as f:
        d = json.load(f)
    if d["format"] == "sgcal-report":
        p = d["parameters"]
        acc = d["accuracy"]
        fig, ax = plt.subplots(figsize=(11, 4.5))
        panel(ax, "sgcal run, scene %s, seed %s: dX %.3f -> %.3f mm, dE %.4f -> %.4f rad"
              % (d["scene"], d["seed"], acc["position_error_before_m"] * 1e3, acc["position_error_after_m"] * 1e3,
                 acc["orientation_error_before_rad"], acc["orientation_error_after_rad"]),
              [p[n]["ground_truth"] for n in NAMES], [p[n]["abs_error_m"] for n in NAMES],
              [abs(p[n]["initial"] - p[n]["ground_truth"]) for n in NAMES])
    elif d["format"] == "sgcal-simulation":
        readings = list(d["readings"].keys())
        fig, axes = plt.subplots(len(readings), 1, figsize=(11, 4.2 * len(readings)), squeeze=False)
        for ax, r in zip(axes[:, 0], readings):
            R = d["readings"][r]
            acc = R["accuracy"]
            panel(ax, "sgcal simulate, %d trials, Table 1 read in %s: dX %.3f -> %.3f mm, dE %.4f -> %.4f rad"
                  % (d["trials"], r, acc["position_error_before_m"] * 1e3, acc["position_error_after_m"] * 1e3,
                     acc["orientation_error_before_rad"], acc["orientation_error_after_rad"]),
                  [d["ground_truth"][n] for n in NAMES], [R["parameters"][n]["mean_abs_error_m"] for n in NAMES])
    else:
        sys.exit("plot_figure5.py: %s: expected an sgcal-report or sgcal-simulation file" % src)
    fig.tight_layout()
    fig.savefig(out, dpi=110)


if __name__ == "__main__":
    main()
