#!/usr/bin/env python3
"""clearance_study.py SGCAL OUT_DIR [--trials 100] [--clearances-um 0,10,20,...]

Detection rate of the joint-clearance test (calib/joint_centre.h) against
the injected clearance c on the paper protocol: `sgcal simulate --readings
deg --joint-clearance-um c` for each c, the fraction of base joints flagged
(at c = 0 the false-alarm rate), written as OUT_DIR/clearance.json and
plotted as OUT_DIR/clearance.png (matplotlib). The test reads the data, not a
method's result, so one method suffices.
"""
import argparse
import json
import os
import subprocess
import sys


def main():
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("sgcal")
    p.add_argument("out")
    p.add_argument("--trials", type=int, default=100)
    p.add_argument("--seed", type=int, default=1)
    p.add_argument("--clearances-um", default="0,10,20,50,100,150,200,300")
    a = p.parse_args()
    os.makedirs(a.out, exist_ok=True)
    rows = []
    for c in [float(x) for x in a.clearances_um.split(",")]:
        d = os.path.join(a.out, "c%g" % c)
        subprocess.run([a.sgcal, "-q", "simulate", "--readings", "deg", "--methods", "paper", "--trials", str(a.trials),
                        "--seed", str(a.seed), "--joint-clearance-um", repr(c), "--out", d, "--force"],
                       check=True, stdout=subprocess.DEVNULL)
        j = json.load(open(os.path.join(d, "simulation.json")))["readings"]["deg"]["joint_clearance"]
        rows.append({"clearance_um": c, "tested": j["joints_tested"], "flagged": j["joints_flagged"],
                     "fraction": j["flagged_fraction"]})
        sys.stderr.write("clearance %6.1f um: %d of %d base joints flagged (%.1f %%)\n" %
                         (c, j["joints_flagged"], j["joints_tested"], 100 * j["flagged_fraction"]))
    with open(os.path.join(a.out, "clearance.json"), "w") as f:
        json.dump({"format": "sgcal-clearance-study", "version": 1, "trials": a.trials, "seed": a.seed, "rows": rows},
                  f, indent=2)
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, ax = plt.subplots(figsize=(6, 3.8))
    ax.plot([r["clearance_um"] for r in rows], [100 * r["fraction"] for r in rows], "o-")
    ax.axhline(5, color="grey", lw=0.8, ls="--")
    ax.axhline(95, color="grey", lw=0.8, ls="--")
    ax.set_xlabel("injected joint clearance c, um (radius of the ball a centre moves in)")
    ax.set_ylabel("base joints flagged, %")
    ax.set_title("Joint-clearance test, paper protocol (deg), %d trials x 6 joints" % a.trials)
    fig.tight_layout()
    fig.savefig(os.path.join(a.out, "clearance.png"), dpi=120)
    print("%s: clearance.json, clearance.png" % a.out)


main()
