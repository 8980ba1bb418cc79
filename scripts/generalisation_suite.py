#!/usr/bin/env python3
"""Issue 11's generalisation suite: `sgcal run` on N varied scenes, one table.

For seeds first..first+N-1: `sgcal scene random --seed S` draws a scene
(platform 0.1-1.5 m, 3-6 cameras, 4-16 mm lenses with or without distortion,
lights, materials, extreme-leg or random-workspace plan; scenes/random_scene.h),
then `sgcal run` renders, detects, calibrates and compares it with the truth,
with an a priori error that scales with the platform (--perturbation-mm =
2 mm x base radius / 0.2 m, deltalab's 2 mm at 0.2 m). The table
(OUT/suite.csv and OUT/suite.md) gives per scene the detection figures against
the truth (report.json "detection_truth"), method ml's dX after calibration
(eq. 13) against the target 1e-4 x the base diameter, and the largest
|identified - true| / predicted standard deviation over the 30 parameters.

Usage: scripts/generalisation_suite.py --sgcal build/bin/sgcal --out suite [--scenes 8] [--first-seed 1]
       [--shots 1] [--samples 12] [--threads 2]
Nothing from here reaches a shell: every command is an argument list.
"""
import argparse
import csv
import json
import math
import os
import subprocess
import sys
import time

import yaml


def log(msg):
    print(f"suite: {msg}", file=sys.stderr, flush=True)


def scene_facts(path):
    with open(path) as f:
        s = yaml.safe_load(f)
    base = s["platform"]["base_joints_m"]
    radius = max(math.hypot(p[0], p[1]) for p in base)
    cams = s["cameras"]
    k = cams[0]["intrinsics"]
    fx = k["fx"]
    dist = cams[0].get("distortion") or k.get("distortion") or [0, 0, 0, 0, 0]
    return {
        "base_diameter_m": 2 * radius,
        "cameras": len(cams),
        "fx_px": fx,
        "distortion": any(abs(d) > 0 for d in dist),
        "plan": s["poses"]["plan"],
    }


def write_tables(out, rows):
    keys = ["seed", "base_diameter_m", "cameras", "fx_px", "distortion", "plan", "perturbation_mm", "frames",
            "strong_found", "strong", "recall_strong", "visible_found", "visible", "ok_on_occluded",
            "ok_on_out_of_view", "offset_rms_px", "offset_median_px", "ml_dX_mm", "dX_over_diameter", "max_z",
            "targets_met", "exit", "wall_s", "missed", "error"]
    with open(os.path.join(out, "suite.csv"), "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=keys, extrasaction="ignore")
        w.writeheader()
        for row in rows:
            w.writerow(row)

    def fmt(v, spec):
        return "-" if v is None else format(v, spec)

    lines = ["| seed | base (m) | cams | fx (px) | dist. | plan | recall (>= 5x noise) | ok on occluded | "
             "offset RMS (px) | ml dX (mm) | dX / D (1e-4) | max z | targets |",
             "|---|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for r in rows:
        if r["exit"] != 0:
            lines.append(f"| {r['seed']} | {r['base_diameter_m']:.3f} | {r['cameras']} | {r['fx_px']:.0f} | "
                         f"{'yes' if r['distortion'] else 'no'} | {r['plan']} | exit {r['exit']}: {r.get('error', '')} "
                         "| | | | | | no |")
            continue
        lines.append(
            f"| {r['seed']} | {r['base_diameter_m']:.3f} | {r['cameras']} | {r['fx_px']:.0f} | "
            f"{'yes' if r['distortion'] else 'no'} | {r['plan']} | {r['strong_found']}/{r['strong']} "
            f"({100 * r['recall_strong']:.1f} %) | {r['ok_on_occluded']} | {r['offset_rms_px']:.4f} | "
            f"{fmt(r['ml_dX_mm'], '.4f')} | {fmt(r['dX_over_diameter'] and r['dX_over_diameter'] * 1e4, '.2f')} | "
            f"{fmt(r['max_z'], '.1f')} | {'met' if r['targets_met'] else 'not met'} |")
    with open(os.path.join(out, "suite.md"), "w") as f:
        f.write("\n".join(lines) + "\n")


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--sgcal", required=True, help="the sgcal executable")
    ap.add_argument("--out", required=True, help="output folder (created; must be empty or absent)")
    ap.add_argument("--scenes", type=int, default=8)
    ap.add_argument("--first-seed", type=int, default=1)
    ap.add_argument("--shots", type=int, default=1)
    ap.add_argument("--samples", type=int, default=12)
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("--methods", default="ml", help="sgcal run --methods (default ml: the targets are method ml's)")
    ap.add_argument("--no-width-rescue", action="store_true",
                    help="sgcal run --no-width-rescue: no second try at a leg of inconsistent width (docs/vision.md)")
    ap.add_argument("--reflections", action="store_true",
                    help="sgcal run --reflections: the environment as a path tracer sees it (docs/render.md)")
    ap.add_argument("--edge-candidates", type=int, default=None,
                    help="sgcal run --edge-candidates N (default: sgcal's own; docs/vision.md)")
    ap.add_argument("--inside-reach-px", type=float, default=None,
                    help="sgcal run --inside-reach-px X (the step fit's reach into the leg; docs/vision.md)")
    ap.add_argument("--pair-width-px", type=float, default=None,
                    help="sgcal run --pair-width-px X (the width check's retry from paired edge points; docs/vision.md)")
    a = ap.parse_args()
    if os.path.exists(a.out) and os.listdir(a.out):
        sys.exit(f"suite: --out {a.out}: not empty; give a new folder")
    os.makedirs(os.path.join(a.out, "scenes"), exist_ok=True)
    rows = []
    for i in range(a.scenes):
        seed = a.first_seed + i
        scene = os.path.join(a.out, "scenes", f"random-{seed}.yaml")
        subprocess.run([a.sgcal, "scene", "random", "--seed", str(seed), "--out", scene], check=True)
        facts = scene_facts(scene)
        perturbation_mm = 2.0 * (facts["base_diameter_m"] / 2) / 0.2
        run_dir = os.path.join(a.out, f"run-{seed}")
        log(f"[{i + 1}/{a.scenes}] seed {seed}: base {facts['base_diameter_m']:.3f} m, {facts['cameras']} cameras, "
            f"fx {facts['fx_px']:.0f} px, distortion {facts['distortion']}, perturbation {perturbation_mm:.3f} mm")
        t0 = time.monotonic()
        proc = subprocess.run([a.sgcal, "run", "--scene", scene, "--out", run_dir, "--shots", str(a.shots),
                               "--samples", str(a.samples), "--threads", str(a.threads),
                               "--perturbation-mm", f"{perturbation_mm:.6g}", "--methods", a.methods]
                              + (["--no-width-rescue"] if a.no_width_rescue else [])
                              + (["--reflections"] if a.reflections else [])
                              + (["--edge-candidates", str(a.edge_candidates)] if a.edge_candidates is not None else [])
                              + (["--inside-reach-px", f"{a.inside_reach_px:g}"] if a.inside_reach_px is not None else [])
                              + (["--pair-width-px", f"{a.pair_width_px:g}"] if a.pair_width_px is not None else []),
                              stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
        wall = time.monotonic() - t0
        with open(os.path.join(a.out, f"run-{seed}.log"), "w") as f:
            f.write(proc.stdout + proc.stderr)
        row = {"seed": seed, **facts, "perturbation_mm": perturbation_mm, "exit": proc.returncode, "wall_s": wall}
        report_path = os.path.join(run_dir, "report.json")
        if proc.returncode == 0 and os.path.exists(report_path):
            with open(report_path) as f:
                r = json.load(f)
            dt = r["detection_truth"]
            ml = r["methods"].get("ml", r["methods"][r["method"]])
            std = ml["calibration"]["predicted_std_m"]
            z = [p["abs_error_m"] / std[name] for name, p in ml["parameters"].items() if std.get(name)]
            dx = ml["accuracy"].get("position_error_after_m")
            row.update({
                "frames": dt["frames"],
                "strong_found": dt["strong_found"], "strong": dt["strong"], "recall_strong": dt["recall_strong"],
                "visible_found": dt["visible_found"], "visible": dt["visible"],
                "ok_on_occluded": dt["ok_on_occluded"], "ok_on_out_of_view": dt["ok_on_out_of_view"],
                "offset_rms_px": dt["offset_rms_px"], "offset_median_px": dt["offset_median_px"],
                "ml_dX_mm": dx * 1e3 if dx is not None else None,
                "dX_over_diameter": dx / facts["base_diameter_m"] if dx is not None else None,
                "max_z": max(z) if z else None,
                "missed": "; ".join(f"{k}: {v}" for k, v in dt["strong_missed"].items()),
            })
            row["targets_met"] = (row["recall_strong"] >= 0.995 and row["ok_on_occluded"] == 0
                                  and row["offset_rms_px"] <= 0.02 and dx is not None
                                  and row["dX_over_diameter"] <= 1e-4 and row["max_z"] is not None and row["max_z"] <= 3)
        else:
            row["error"] = (proc.stderr.strip().splitlines() or ["?"])[-1]
            row["targets_met"] = False
        log(f"  exit {proc.returncode} in {wall:.0f} s" + (
            f": recall {row.get('strong_found')}/{row.get('strong')}, ok on occluded {row.get('ok_on_occluded')}, "
            f"offset RMS {row.get('offset_rms_px', 0):.4f} px, ml dX {row.get('ml_dX_mm')} mm, max z {row.get('max_z')}"
            if proc.returncode == 0 else f": {row.get('error')}"))
        rows.append(row)
        write_tables(a.out, rows)  # after every scene: a long suite shows its table so far
    with open(os.path.join(a.out, "suite.md")) as f:
        print(f.read(), end="")
    return 0 if all(r["exit"] == 0 for r in rows) else 1


if __name__ == "__main__":
    sys.exit(main())
