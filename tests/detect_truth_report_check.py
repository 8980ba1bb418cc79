#!/usr/bin/env python3
"""detect_truth_report_check.py TRUTH_REPORT_JSON

`sgcal detect --truth-report` on the flat CLI render (tests/CMakeLists.txt):
the file follows docs/file-formats.md, and on flat, noise-free images every
fully visible leg is found and the outlines sit on the analytic lines within
the flat-geometry bounds (conventions.md: 0.005 px mean; issue 14's RMS 0.02 px).
"""
import json
import sys

j = json.load(open(sys.argv[1]))
assert j["format"] == "sgcal-detection-truth" and j["version"] == 1, j
t = j["detection_truth"]
for f in ("frames", "observed_legs", "visible", "visible_found", "fully_visible", "strong", "strong_found",
          "recall_strong", "strong_missed", "hidden", "ok_on_occluded", "ok_on_out_of_view", "offset_samples",
          "offset_rms_px", "offset_median_px", "offset_max_px", "offset_mean_outward_px"):
    assert f in t, f
assert t["frames"] == 45 and t["offset_samples"] > 0, t
assert t["recall_strong"] == 1.0 and t["ok_on_occluded"] == 0, t
assert abs(t["offset_mean_outward_px"]) <= 0.005, t
assert t["offset_rms_px"] <= 0.02, t
print("flat render: recall %d/%d, offset RMS %.4f px, mean outward %+.5f px" %
      (t["strong_found"], t["strong"], t["offset_rms_px"], t["offset_mean_outward_px"]))
