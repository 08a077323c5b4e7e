#!/usr/bin/env bash
# The replay page in a real browser: a short `annloc localize` run writes
# view.html, headless Chromium opens it (view_page_check.mjs, the DevTools
# protocol over a pipe), and `annloc view` refuses a run directory that
# lacks its files. Skipped (exit 77) when chromium or node is absent.
ANNLOC=$1 SCRATCH=$2
rm -rf "$SCRATCH"; mkdir -p "$SCRATCH"
source "$(dirname "$0")/../cli/lib.sh"
HERE=$(cd "$(dirname "$0")" && pwd)

CHROMIUM=${CHROMIUM:-$(command -v chromium || command -v chromium-browser || true)}
if [ -z "$CHROMIUM" ] || ! command -v node >/dev/null 2>&1; then
  echo "SKIP: the browser test needs Debian's chromium and node (scripts/install-deps.sh installs them)"
  exit 77
fi

# A global MCL run: the particles converge, the page has a trajectory.
expect_ok "$ANNLOC" localize rooms --method mcl --scenario global --duration 30 -o "$SCRATCH/run"
grep -q "^view: $SCRATCH/run/view.html" "$SCRATCH/out.txt" && pass || fail "localize does not print the view: $(cat "$SCRATCH/out.txt")"
for f in view.html view_frames.jsonl view_map.png; do
  [ -s "$SCRATCH/run/$f" ] && pass || fail "localize did not write $f"
done

# The page itself, in the browser.
if node "$HERE/view_page_check.mjs" "$CHROMIUM" "$SCRATCH/run/view.html" "$SCRATCH/shot.png" \
    >"$SCRATCH/browser.txt" 2>&1; then pass; else fail "browser checks:"; fi
cat "$SCRATCH/browser.txt"

# `annloc view` rebuilds the page elsewhere, and refuses a malformed run.
expect_ok "$ANNLOC" view "$SCRATCH/run" -o "$SCRATCH/again.html" --max-frames 50
[ -s "$SCRATCH/again.html" ] && pass || fail "annloc view -o did not write the page"
mkdir -p "$SCRATCH/bad"
expect_bad_input "$SCRATCH/bad/view.html" "missing .*bad/view_frames.jsonl" "$ANNLOC" view "$SCRATCH/bad"
cp "$SCRATCH/run/view_frames.jsonl" "$SCRATCH/bad/"
expect_bad_input "$SCRATCH/bad/view.html" "missing .*bad/view_map.png" "$ANNLOC" view "$SCRATCH/bad"
cp "$SCRATCH/run/view_map.png" "$SCRATCH/bad/"
echo '{"t": 1, "agents": [' >>"$SCRATCH/bad/view_frames.jsonl"
expect_bad_input "$SCRATCH/bad/view.html" "bad/view_frames.jsonl:[0-9]*: invalid JSON" "$ANNLOC" view "$SCRATCH/bad"
finish
