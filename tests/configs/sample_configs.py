#!/usr/bin/env python3
"""Valid configurations off the default path.

  sample_configs.py ANNLOC CONFIG_PROBE SCRATCH --runs N --seed S [--skip a,b]

For each experiment (`annloc experiment list`, less --skip), config_probe
gives the keys its --quick run reads, with their values and the types,
ranges and choices its config code checks. Each of the N runs (spread over
the experiments in turn, chosen with a seeded random.Random) sets
--keys-per-run of one experiment's keys to other values the checks accept:
a bool flipped, another choice, a number near its --quick value (x0.5 to
x1.5 within its range, or anywhere in a range no wider than the value
itself: probabilities, scales), integers likewise, the elements of short
number lists. Free strings (paths, names) keep their values. Every run
must end with exit 0 and a metrics.json, or with exit 2, exactly one line
"annloc: error: ..." naming one of the keys set (a combination refused on
purpose) and no output directory left. Any other end (a crash, a sanitizer
report, an internal error, a timeout) fails the test and prints the
command that repeats it.
"""
import argparse
import json
import os
import random
import shutil
import subprocess
import sys


def probe(probe_exe, name):
    out = subprocess.run([probe_exe, name], capture_output=True, text=True, timeout=600)
    if out.returncode != 0:
        raise SystemExit(f"config_probe {name}: exit {out.returncode}: {out.stderr.strip()}")
    return json.loads(out.stdout)["keys"]


def number(text):
    return float(text)


def fmt(v, integer):
    return str(int(v)) if integer else repr(float(f"{v:.6g}"))


def sample_number(rng, d, lo, hi, integer):
    """A value the key's checks accept, near its quick value d."""
    lo = -1e300 if lo is None else lo
    hi = 1e300 if hi is None else hi
    if hi - lo <= 2 * max(abs(d), 1.0) and hi - lo < 1e6:
        a, b = lo, hi  # a narrow range: anywhere in it
    elif d != 0:
        a, b = sorted((d * 0.5, d * 1.5))
        if integer and d > 0:
            b = max(b, d + 2)
        a, b = max(a, lo), min(b, hi)
    else:
        a, b = max(lo, 0.0), min(hi, max(lo, 0.0) + (2 if integer else 1))
    if a > b:
        return None
    if integer:
        a, b = int(-(-a // 1)), int(b // 1)
        if a > b:
            return None
        choices = [v for v in range(a, b + 1) if v != d] or [a]
        return rng.choice(choices)
    return rng.uniform(a, b)


def sample(rng, key):
    kind, d = key["kind"], key["default"]
    if kind == "bool":
        return "false" if d == "true" else "true"
    if kind == "choice":
        other = [c for c in key["choices"] if c != d]
        return rng.choice(other) if other else None
    if kind in ("int", "number"):
        v = sample_number(rng, number(d), key.get("min"), key.get("max"), kind == "int")
        return None if v is None else fmt(v, kind == "int")
    if kind == "list" and 1 <= len(d) <= 4:
        try:
            values = [number(x) for x in d]
        except ValueError:
            return None
        integer = all(x.lstrip("-").isdigit() for x in d)
        out = []
        for v in values:
            s = sample_number(rng, v, 1 if integer and v >= 1 else None, None, integer)
            out.append(fmt(v if s is None else s, integer))
        return "[" + ", ".join(out) + "]"
    return None


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("annloc")
    ap.add_argument("probe")
    ap.add_argument("scratch")
    ap.add_argument("--runs", type=int, default=20)
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--keys-per-run", type=int, default=3)
    ap.add_argument("--skip", default="")
    ap.add_argument("--timeout", type=float, default=600)
    args = ap.parse_args()
    shutil.rmtree(args.scratch, ignore_errors=True)
    os.makedirs(args.scratch)
    rng = random.Random(args.seed)
    listed = subprocess.run([args.annloc, "experiment", "list"], capture_output=True, text=True,
                            check=True).stdout.split("\n")
    skip = set(filter(None, args.skip.split(",")))
    names = [line.split()[0] for line in listed if line.strip()]
    names = [n for n in names if n not in skip]
    if len(names) < 3:
        raise SystemExit(f"only {len(names)} experiments: {names}")
    keys = {}
    for n in names:
        keys[n] = [k for k in probe(args.probe, n) if sample(random.Random(0), k) is not None]
        ranged = sum(1 for k in keys[n] if "min" in k or "choices" in k)
        print(f"{n}: {len(keys[n])} keys sampled ({ranged} with a checked range or choices)")
    failures, ok, refused = [], 0, 0
    for i in range(args.runs):
        name = names[i % len(names)]
        if not keys[name]:
            continue
        chosen = rng.sample(keys[name], min(args.keys_per_run, len(keys[name])))
        sets = [f"{k['key']}={sample(rng, k)}" for k in chosen]
        out = os.path.join(args.scratch, f"run{i}_{name}")
        cmd = [args.annloc, "experiment", name, "--quick", "--seed", str(rng.randrange(1, 1000)),
               "--threads", "2", "-o", out]
        for s in sets:
            cmd += ["--set", s]
        shown = " ".join(cmd)
        try:
            r = subprocess.run(cmd, capture_output=True, timeout=args.timeout)
        except subprocess.TimeoutExpired:
            failures.append(f"timeout after {args.timeout} s: {shown}")
            continue
        err = r.stderr.decode("utf-8", "replace")
        errors = [line for line in err.splitlines() if line.startswith("annloc: error: ")]
        if r.returncode == 0 and os.path.isfile(os.path.join(out, "metrics.json")):
            ok += 1
            print(f"ok: {name} {' '.join(sets)}")
            shutil.rmtree(out, ignore_errors=True)
        elif r.returncode == 2 and len(errors) == 1 and err.count("\n") <= 1:
            named = any(k["key"].split(".")[-1] in errors[0] for k in chosen)
            if not named:
                failures.append(f"error names none of the keys set: {errors[0]}: {shown}")
            elif os.path.exists(out):
                failures.append(f"exit 2 left {out}: {shown}")
            else:
                refused += 1
                print(f"refused: {name} {' '.join(sets)}: {errors[0]}")
        else:
            tail = err.strip().splitlines()[-3:]
            failures.append(f"exit {r.returncode}: {shown}: {' | '.join(tail)}")
    print(f"{args.runs} sampled runs: {ok} exit 0, {refused} refused with a clear error, "
          f"{len(failures)} failed")
    for f in failures:
        print("FAIL:", f, file=sys.stderr)
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
