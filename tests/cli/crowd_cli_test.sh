#!/usr/bin/env bash
# Multi-robot worlds: `annloc drive` writes one log per robot and a view of
# every agent, the same seed gives the same bytes, and bad robots, people and
# items are errors naming the entity and the line.
ANNLOC=$1 SCRATCH=$2
rm -rf "$SCRATCH"; mkdir -p "$SCRATCH"
source "$(dirname "$0")/lib.sh"

expect_ok "$ANNLOC" drive rooms-crowd --duration 20 --seed 4 -o "$SCRATCH/a.log"
for r in scout rover; do
  [ -s "$SCRATCH/a.$r.log" ] && pass || fail "no log for robot $r"
  grep -q '^TRUEPOS' "$SCRATCH/a.$r.log" && pass || fail "log of $r lacks TRUEPOS"
done
# Each log holds its own robot: the scout starts at (2, 6), the rover at (12, 3).
grep -m1 '^TRUEPOS' "$SCRATCH/a.scout.log" | grep -qE '^TRUEPOS 2\.0+ 6\.0+ ' && pass ||
  fail "scout's truth: $(grep -m1 '^TRUEPOS' "$SCRATCH/a.scout.log")"
grep -m1 '^TRUEPOS' "$SCRATCH/a.rover.log" | grep -qE '^TRUEPOS 12\.0+ 3\.0+ ' && pass ||
  fail "rover's truth: $(grep -m1 '^TRUEPOS' "$SCRATCH/a.rover.log")"
[ -s "$SCRATCH/a_view.html" ] && pass || fail "no view page"
for id in scout rover ann bob cem cart; do
  head -1 "$SCRATCH/a_view_frames.jsonl" | grep -q "\"$id\"" && pass || fail "view lacks agent $id"
done
expect_ok "$ANNLOC" drive rooms-crowd --duration 20 --seed 4 -o "$SCRATCH/b.log"
cmp -s "$SCRATCH/a.scout.log" "$SCRATCH/b.scout.log" && cmp -s "$SCRATCH/a.rover.log" "$SCRATCH/b.rover.log" &&
  pass || fail "same seed, different logs"
cmp -s "$SCRATCH/a_view_frames.jsonl" "$SCRATCH/b_view_frames.jsonl" && pass || fail "same seed, different people"
expect_ok "$ANNLOC" drive rooms-crowd --duration 20 --seed 5 -o "$SCRATCH/c.log"
cmp -s "$SCRATCH/a.rover.log" "$SCRATCH/c.rover.log" && fail "different seeds, same log" || pass

# Bad entities: one error line naming the entity and the line, exit 2, no logs.
mkdir -p "$SCRATCH/w"; cp -r worlds/rooms "$SCRATCH/w/"
world() {  # world NAME ENTITIES...: a rooms world file with the given lines
  local f="$SCRATCH/w/$1.yaml"; shift
  { echo "map: {yaml: rooms/map.yaml}"; printf '%s\n' "$@"; } >"$f"
}
world overlap "robots:" \
  "  - {name: r1, start: [2, 6, 0], laser: {preset: \"360\"}, pattern: stand}" \
  "  - {name: r2, start: [2.3, 6, 0], laser: {preset: \"360\"}, pattern: stand}"
expect_bad_input "$SCRATCH/x.r1.log" "overlap.yaml:4: robot 'r2' overlaps robot 'r1'" \
  "$ANNLOC" drive "$SCRATCH/w/overlap.yaml" -o "$SCRATCH/x.log"
world nolaser "robots:" "  - {name: r1, start: [2, 6, 0], pattern: spiral}"
expect_bad_input "$SCRATCH/x.r1.log" "nolaser.yaml:3: robot 'r1' has no laser" \
  "$ANNLOC" drive "$SCRATCH/w/nolaser.yaml" -o "$SCRATCH/x.log"
world inwall "people:" "  - {name: eve, start: [0.1, 6]}"
expect_bad_input "" "inwall.yaml:3: person 'eve' is inside a wall" \
  "$ANNLOC" drive "$SCRATCH/w/inwall.yaml" -o "$SCRATCH/x.log"
world leaves "people:" "  - name: eve" "    path: [[2, 6], [2, 9]]"
expect_bad_input "" "leaves.yaml:4: person 'eve': the leg from waypoint 0 .* leaves the free space" \
  "$ANNLOC" drive "$SCRATCH/w/leaves.yaml" -o "$SCRATCH/x.log"
world robotwall "robots:" "  - {name: r1, start: [12, 6.95, 0], laser: {preset: sick}, pattern: stand}"
expect_bad_input "$SCRATCH/x.r1.log" "robotwall.yaml:3: robot 'r1' starts inside a wall" \
  "$ANNLOC" drive "$SCRATCH/w/robotwall.yaml" -o "$SCRATCH/x.log"
world item "movables:" "  - {name: crate, position: [10, 30], radius: 0.5}"
expect_bad_input "" "item.yaml:3: movable item 'crate' is inside a wall or off the map" \
  "$ANNLOC" drive "$SCRATCH/w/item.yaml" -o "$SCRATCH/x.log"
expect_bad_input "$SCRATCH/x.log" "--path is required" "$ANNLOC" drive rooms -o "$SCRATCH/x.log"
finish
