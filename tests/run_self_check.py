#!/usr/bin/env python3
"""run_self_check.py REPORT_JSON

The per-method verdict of `sgcal run` (calib/consistency.h) against what the
truth says: ml's own result is consistent with the data by construction
(likelihood ratio ~0); a method whose dX after calibration is more than 10x
ml's must be flagged inconsistent, without the truth; every ok method carries
the self-check figures and a verdict line.
"""
import json
import sys

report = json.load(open(sys.argv[1]))
methods = report["methods"]
ml = methods["ml"]
assert ml["status"] == "ok", ml
assert ml["self_check"]["consistent"] is True, ml["self_check"]
assert ml["self_check"]["likelihood_ratio"] < 1.0, ml["self_check"]
ml_dx = ml["accuracy"]["position_error_after_m"]
for name, m in methods.items():
    if m["status"] != "ok":
        assert m.get("error"), (name, m)
        continue
    c = m["self_check"]
    for f in ("likelihood_ratio", "dof", "threshold", "consistent", "plane_rms_m", "free_plane_rms_m"):
        assert f in c, (name, f)
    assert m["verdict"].startswith("consistent") == c["consistent"], (name, m["verdict"])
    dx = m["accuracy"]["position_error_after_m"]
    if dx is None or dx > 10 * ml_dx:
        assert c["consistent"] is False, (name, dx, ml_dx, c)
        print("%s: dX %s mm, flagged: %s" % (name, "FK failed" if dx is None else "%.3f" % (dx * 1e3), m["verdict"]))
print("ml: dX %.3f mm, %s" % (ml_dx * 1e3, ml["verdict"]))
