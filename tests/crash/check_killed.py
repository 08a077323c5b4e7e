#!/usr/bin/env python3
"""After a run was killed: no partial file under a final name.

  check_killed.py REFERENCE KILLED

REFERENCE is the output of an uninterrupted run, KILLED the output of the
same command killed (SIGKILL) part way. Every file in KILLED under a final
name (not one of the TEMPORARY names a killed process leaves) must be one the uninterrupted run writes,
and complete (each tree's own path read as "OUT"): JSON files parse and, timing fields dropped, equal the
reference's; every other file equals the reference byte for byte, except
the files that hold times (VOLATILE), which must have as many lines as the
reference's and end with a newline. Prints one line per defect; exit 1 if any. A missing KILLED tree (the
run was killed before it made its directory) is fine.
"""
import json
import os
import re
import sys

sys.path.insert(0, os.path.join(os.path.dirname(__file__), "..", "determinism"))
from compare_runs import first_difference, strip  # noqa: E402

# Temporaries of a killed process: io::AtomicFile's ".NAME.tmpPID", the
# figure writer's ".NAME.png.tmpPID_N" and ".gnuplotPID_N.log", a model
# directory's ".DIR.tmp".
TEMPORARY = re.compile(r"^\.(.+\.tmp[0-9_]*|gnuplot[0-9_]+\.log)$")
# Files whose text holds measured times: complete when they have the
# reference's line count.
VOLATILE = re.compile(r"(^|/)(report\.md|selection\.md|.*\.csv)$")


def final_files(root):
    for d, dirs, files in os.walk(root):
        dirs[:] = [x for x in dirs if not TEMPORARY.match(x)]
        for f in files:
            if not TEMPORARY.match(f):
                yield os.path.relpath(os.path.join(d, f), root)


def main():
    ref, killed = sys.argv[1], sys.argv[2]
    bad = checked = 0
    if not os.path.exists(killed):
        print("compared 0 files, 0 defects (no output yet)")
        return 0
    for f in final_files(killed):
        checked += 1
        pk, pr = os.path.join(killed, f), os.path.join(ref, f)
        if not os.path.exists(pr):
            print(f"{f}: not written by the uninterrupted run")
            bad += 1
            continue
        # Each tree's own path (in notes, the re-run line) reads "OUT".
        data = open(pk, "rb").read().replace(os.path.abspath(killed).encode(), b"OUT")
        want = open(pr, "rb").read().replace(os.path.abspath(ref).encode(), b"OUT")
        if f.endswith(".json"):
            try:
                d = first_difference(strip(json.loads(data)), strip(json.loads(want)))
            except ValueError as e:
                print(f"{f}: not JSON: {e}")
                bad += 1
                continue
            if d:
                print(f"{f}: differs at {d}")
                bad += 1
        elif VOLATILE.search(f):
            if data.count(b"\n") != want.count(b"\n") or not data.endswith(b"\n"):
                lines, ref_lines = data.count(b"\n"), want.count(b"\n")
                print(f"{f}: {lines} lines, the uninterrupted run's {ref_lines}")
                bad += 1
        elif data != want:
            print(f"{f}: {len(data)} bytes differ from the uninterrupted run's {len(want)}")
            bad += 1
    print(f"compared {checked} files, {bad} defects")
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
