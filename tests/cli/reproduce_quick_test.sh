#!/usr/bin/env bash
# `annloc reproduce --quick`: every experiment runs for real, the report and
# each metrics.json exist and are sane (loose bounds, not the targets).
ANNLOC=$1 SCRATCH=$2
rm -rf "$SCRATCH"; mkdir -p "$SCRATCH"
source "$(dirname "$0")/lib.sh"

start=$(date +%s)
expect_ok "$ANNLOC" reproduce --quick -o "$SCRATCH/out"
echo "reproduce --quick took $(( $(date +%s) - start )) s"
[ -s "$SCRATCH/out/report/index.html" ] && pass || fail "no index.html"
[ -s "$SCRATCH/out/report/report.md" ] && pass || fail "no report.md"
python3 - "$SCRATCH/out" <<'PY' && pass || fail "metrics sanity"
import json, math, os, sys
out = sys.argv[1]
names = [d for d in os.listdir(out) if os.path.isfile(os.path.join(out, d, "metrics.json"))]
assert len(names) >= 3, names
def leaves(x, path=""):
    if isinstance(x, dict):
        for k, v in x.items(): yield from leaves(v, path + "/" + k)
    elif isinstance(x, list):
        for i, v in enumerate(x): yield from leaves(v, path + "/" + str(i))
    else:
        yield path, x
for n in names:
    m = json.load(open(os.path.join(out, n, "metrics.json")))
    for path, v in leaves(m):
        if isinstance(v, float):
            assert math.isfinite(v), (n, path, v)
        if v is None or isinstance(v, (bool, str)):
            continue
        if path.endswith("/median") and "heading_error_deg" in path:
            assert 0 <= v <= 180, (n, path, v)
        if path.endswith("/median") and "position_error_m" in path:
            assert 0 <= v <= 100, (n, path, v)
print("experiments:", sorted(names))
PY
grep -q "<img" "$SCRATCH/out/report/index.html" && pass || fail "report has no figures"
finish
