#!/usr/bin/env python3
"""Compares two output trees of the same annloc command.

  compare_runs.py A B [--ignore NAME,...]

Every metrics.json must be equal after dropping the timing fields (by name,
TIMING below) and reading each tree's own path as "OUT", every .net file and every file of a model directory (any
file under a directory holding model.json) byte for byte, and both trees
must hold the same such files. Prints one line per difference (the path and
the first differing JSON pointer) and exits 1 if there is any. --ignore drops more fields by name (the
accounting of a resumed run: cells_computed).
"""
import json
import os
import re
import sys

# Measured times and speeds, and the thread count the run was given: the only
# fields allowed to differ between two runs of the same command and seed.
TIMING = re.compile(
    r"^(threads|wall_time_s|wall_seconds|compute_seconds|cells_per_second|adapting_run_s|"
    r"update_us)$|(_us|_us_median|_us_per_scan|training_time_s|training_wall_s|"
    r"training_cpu_s|us_per_call)$")


def compared_files(root):
    out = set()
    model_dirs = [d for d, _, files in os.walk(root) if "model.json" in files]
    for d, _, files in os.walk(root):
        in_model = any(d == m or d.startswith(m + os.sep) for m in model_dirs)
        for f in files:
            if f.endswith(".tmp") or ".tmp." in f:
                continue
            if f == "metrics.json" or f.endswith(".net") or in_model:
                out.add(os.path.relpath(os.path.join(d, f), root))
    return out


IGNORED = set()


def strip(x, root=None):
    """x without timing fields; with 'root', the output directory's path in
    strings (notes naming the files) reads "OUT"."""
    if root is not None:
        root = os.path.abspath(root)
    if isinstance(x, str) and root:
        return x.replace(root, "OUT")
    if isinstance(x, dict):
        # A target on a timing metric: its value and outcome are timings too.
        timed = isinstance(x.get("metric"), str) and TIMING.search(x["metric"].split("/")[-1])
        return {
            k: strip(v, root)
            for k, v in x.items()
            if not TIMING.search(k) and k not in IGNORED and not (timed and k in ("value", "met"))
        }
    if isinstance(x, list):
        return [strip(v, root) for v in x]
    return x


def first_difference(a, b, path=""):
    if type(a) is not type(b):
        return path or "/"
    if isinstance(a, dict):
        for k in sorted(set(a) | set(b)):
            if k not in a or k not in b:
                return path + "/" + k
            d = first_difference(a[k], b[k], path + "/" + k)
            if d:
                return d
        return None
    if isinstance(a, list):
        if len(a) != len(b):
            return path + " (length)"
        for i, (u, v) in enumerate(zip(a, b)):
            d = first_difference(u, v, path + "/" + str(i))
            if d:
                return d
        return None
    return None if a == b else (path or "/")


def main():
    a_root, b_root = sys.argv[1], sys.argv[2]
    if len(sys.argv) > 4 and sys.argv[3] == "--ignore":
        IGNORED.update(sys.argv[4].split(","))
    a_files, b_files = compared_files(a_root), compared_files(b_root)
    bad = 0
    for f in sorted(a_files ^ b_files):
        print(f"{f}: only in {a_root if f in a_files else b_root}")
        bad += 1
    if not a_files:
        print(f"{a_root}: no metrics.json, .net or model files")
        bad += 1
    for f in sorted(a_files & b_files):
        pa, pb = os.path.join(a_root, f), os.path.join(b_root, f)
        if os.path.basename(f) == "metrics.json" or f.endswith("model.json"):
            ja, jb = strip(json.load(open(pa)), a_root), strip(json.load(open(pb)), b_root)
            d = first_difference(ja, jb)
            if d:
                print(f"{f}: differs at {d}")
                bad += 1
        elif open(pa, "rb").read() != open(pb, "rb").read():
            print(f"{f}: bytes differ")
            bad += 1
    print(f"compared {len(a_files & b_files)} files, {bad} differences")
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
