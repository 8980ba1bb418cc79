#!/usr/bin/env python3
"""run_self_check.py REPORT_JSON

The per-method verdict of `sgcal run` (calib/solution_check.h) against what
the truth says: ml's own result is consistent with the data by construction
(likelihood ratio ~0) and plausible; a method whose dX after calibration is
more than 10x ml's must be flagged inconsistent or implausible, without the
truth; every ok method carries the self-check figures and a verdict line.
"""
import json
import sys

report = json.load(open(sys.argv[1]))
methods = report["methods"]
ml = methods["ml"]
assert ml["status"] == "ok", ml
assert ml["self_check"]["consistent"] is True, ml["self_check"]
assert ml["self_check"]["likelihood_ratio"] < 1.0, ml["self_check"]
assert ml["solution_check"]["verdict"] == "plausible", ml["solution_check"]
ml_dx = ml["accuracy"]["position_error_after_m"]
for name, m in methods.items():
    if m["status"] != "ok":
        assert m.get("error"), (name, m)
        continue
    c = m["self_check"]
    for f in ("likelihood_ratio", "dof", "threshold", "consistent", "plane_rms_m", "free_plane_rms_m"):
        assert f in c, (name, f)
    v = m["solution_check"]
    assert v["verdict"] in ("plausible", "inconsistent", "implausible"), (name, v)
    assert m["verdict"].startswith(v["verdict"]), (name, m["verdict"])
    assert (v["verdict"] == "implausible") == bool(v["problems"]), (name, v)
    if v["verdict"] != "implausible":
        assert (v["verdict"] == "plausible") == c["consistent"], (name, v, c)
    dx = m["accuracy"]["position_error_after_m"]
    if dx is None or dx > 10 * ml_dx:
        assert c["consistent"] is False or v["verdict"] == "implausible", (name, dx, ml_dx, c, v)
        print("%s: dX %s mm, flagged: %s" % (name, "FK failed" if dx is None else "%.3f" % (dx * 1e3), m["verdict"]))
print("ml: dX %.3f mm, %s" % (ml_dx * 1e3, ml["verdict"]))
