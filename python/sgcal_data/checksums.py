"""Checking a dataset's files against the SHA-256 sums of its manifest."""

import hashlib
import os

from .dataset import read_manifest

__all__ = ["verify_checksums", "sha256_file"]


def sha256_file(path, chunk=1 << 20):
    h = hashlib.sha256()
    with open(path, "rb") as f:
        for block in iter(lambda: f.read(chunk), b""):
            h.update(block)
    return h.hexdigest()


def verify_checksums(root, raise_on_error=False):
    """Problems found (a list of strings; empty when every file matches).

    Checks each frame's image, mask, depth and truth against manifest.json's sha256, and scene.yaml and
    spec.yaml against run.scene_sha256 / run.spec_sha256. With raise_on_error, a non-empty result raises
    ValueError listing them.
    """
    root = os.fspath(root)
    m = read_manifest(root)
    problems = []
    for n, e in enumerate(m["frames"]):
        sums = e.get("sha256")
        if not isinstance(sums, dict):
            problems.append(f"manifest.json: frames[{n}].sha256: missing")
            continue
        for role in ("image", "mask", "depth", "truth"):
            rel = e[role]
            path = os.path.join(root, rel)
            if role not in sums:
                problems.append(f"manifest.json: frames[{n}].sha256.{role}: missing")
            elif not os.path.isfile(path):
                problems.append(f"{rel}: missing (frames[{n}].{role})")
            elif sha256_file(path) != sums[role]:
                problems.append(f"{rel}: does not match manifest.json frames[{n}].sha256.{role}")
    run = m.get("run", {})
    for name, key in (("scene.yaml", "scene_sha256"), ("spec.yaml", "spec_sha256")):
        path = os.path.join(root, m.get(name.split(".")[0], name))
        if key not in run:
            problems.append(f"manifest.json: run.{key}: missing")
        elif not os.path.isfile(path):
            problems.append(f"{name}: missing")
        elif sha256_file(path) != run[key]:
            problems.append(f"{name}: does not match manifest.json run.{key}")
    if raise_on_error and problems:
        raise ValueError(f"{root}: {len(problems)} checksum problems: " + "; ".join(problems[:10]))
    return problems
