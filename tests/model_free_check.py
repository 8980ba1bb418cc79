#!/usr/bin/python3
"""model_free_check.py DATASET OBSERVATIONS MIN_RECALL
Checks `sgcal detect --model-free` against the exact truth: the fraction of
legs in view found as a cylinder (both lines within 2 px and 0.02 rad of the
analytic outlines), every match oriented as conventions.md, median offset."""
import json, sys, math
d = sys.argv[1]; obs = json.load(open(sys.argv[2])); min_recall = float(sys.argv[3])
man = json.load(open(d + '/manifest.json'))
truth = {f['id']: json.load(open(d + '/' + f['truth'])) for f in man['frames']}
found = total = oriented = extra = 0; errs = []
for f in obs['frames']:
    t = truth[f['id']]
    cams = t['camera']
    cyl = [c for c in f['cylinders'] if c['status'] == 'ok']
    matched = set()
    for leg in t['legs']:
        if not leg['in_view']: continue
        if leg['index'] not in [1,2,3,4,5,6]: continue
        total += 1
        best = None
        for ci, c in enumerate(cyl):
            for order in (0, 1):
                l1 = c['lines_px'][order]; l2 = c['lines_px'][1 - order]
                def dist(a, b):
                    # compare lines ignoring sign: angle and offset at the truth segment midpoint
                    ang = math.acos(min(1, abs(a[0]*b[0] + a[1]*b[1])))
                    return ang
                T1, T2 = leg['lines_px']
                s = leg['segments_px'][0]; mid = [(s[0][0]+s[1][0])/2, (s[0][1]+s[1][1])/2]
                off1 = abs(l1[0]*mid[0] + l1[1]*mid[1] + l1[2]); 
                s2 = leg['segments_px'][1]; mid2 = [(s2[0][0]+s2[1][0])/2, (s2[0][1]+s2[1][1])/2]
                off2 = abs(l2[0]*mid2[0] + l2[1]*mid2[1] + l2[2])
                if off1 < 2 and off2 < 2 and dist(l1, T1) < 0.02 and dist(l2, T2) < 0.02:
                    same = (l1[0]*T1[0] + l1[1]*T1[1]) > 0 and order == 0
                    best = (ci, same, max(off1, off2))
        if best:
            found += 1; matched.add(best[0]); oriented += best[1]; errs.append(best[2])
    extra += len(cyl) - len(matched)
errs.sort()
print("true legs in view %d: found %d (%.0f %%), oriented as conventions.md %d; median offset %.3f px; unmatched candidates %d" % (total, found, 100.0*found/total, oriented, errs[len(errs)//2] if errs else -1, extra))
assert total > 0 and found >= min_recall * total, "recall %d/%d below %.2f" % (found, total, min_recall)
assert oriented == found, "%d of %d matches not oriented as conventions.md" % (found - oriented, found)
assert errs[len(errs) // 2] < 0.05, "median offset %.3f px" % errs[len(errs) // 2]
