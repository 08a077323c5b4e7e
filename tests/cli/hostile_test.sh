#!/usr/bin/env bash
# Hostile inputs, one per case, grouped by format: each must end with exit 2,
# one "annloc: error:" line matching a pattern, no raw control bytes on the
# terminal, no output left behind (the output directory stays empty), no
# input destroyed, and no more than 20 s of CPU and (Release) 3 GB of memory.
# Usage: hostile_test.sh ANNLOC SCRATCH
ANNLOC=$1 SCRATCH=$2
rm -rf "$SCRATCH"; mkdir -p "$SCRATCH/in" "$SCRATCH/out"
source "$(dirname "$0")/lib.sh"
IN=$SCRATCH/in OUT=$SCRATCH/out
declare -A COUNT
# Under the sanitizers the shadow memory needs a large address space.
VMEM_KB=3000000
if ! (ulimit -v $VMEM_KB; "$ANNLOC" --version >/dev/null 2>&1); then VMEM_KB=unlimited; fi

# hostile FORMAT PATTERN CMD...
hostile() {
  local format=$1 pattern=$2; shift 2
  COUNT[$format]=$(( ${COUNT[$format]:-0} + 1 ))
  rm -rf "$OUT"; mkdir -p "$OUT"
  local before; before=$(cd "$IN" && find . -type f -exec cksum {} + | sort)
  local vmem=${CASE_VMEM_KB:-$VMEM_KB}
  [ "$VMEM_KB" = unlimited ] && vmem=unlimited
  (ulimit -v $vmem; ulimit -t 20; timeout 120 "$@") >"$SCRATCH/stdout.txt" 2>"$SCRATCH/err.txt"
  local rc=$?
  local err; err=$(cat "$SCRATCH/err.txt")
  if [ $rc -ne 2 ]; then fail "[$format] exit $rc (expected 2): $* :: ${err:0:300}"; return; fi
  if [ "$(wc -l <"$SCRATCH/err.txt")" -ne 1 ] || ! grep -q '^annloc: error: ' "$SCRATCH/err.txt"; then
    fail "[$format] not one 'annloc: error:' line: $* :: ${err:0:300}"; return
  fi
  if ! grep -qE -- "$pattern" "$SCRATCH/err.txt"; then
    fail "[$format] message does not match '$pattern': $* :: ${err:0:300}"; return
  fi
  if LC_ALL=C grep -q $'[\x01-\x08\x0b-\x1f\x7f]' "$SCRATCH/err.txt"; then
    fail "[$format] raw control bytes in the message: $*"; return
  fi
  if grep -q 'internal error\|FLASER: FLASER\|bad_alloc\|filesystem error' "$SCRATCH/err.txt"; then
    fail "[$format] unclear message: $* :: ${err:0:300}"; return
  fi
  if [ -n "$(ls -A "$OUT")" ]; then fail "[$format] output left behind: $(ls -A "$OUT") by: $*"; return; fi
  local after; after=$(cd "$IN" && find . -type f -exec cksum {} + | sort)
  if [ "$before" != "$after" ]; then fail "[$format] an input changed: $*"; return; fi
  pass
}

W=worlds/arena.yaml
# ---- fixtures -------------------------------------------------------------
mkpgm() { printf 'P5\n%s %s\n255\n' "$2" "$3" >"$IN/$1"; head -c "$4" /dev/zero | tr '\0' '\376' >>"$IN/$1"; }
mkyaml() { printf 'image: %s\nresolution: 0.05\norigin: [0, 0, 0]\n' "$2" >"$IN/$1"; }
mkpgm huge.pgm 1000000 1000000 50000; mkyaml huge.yaml huge.pgm
mkpgm big.pgm 100000 100000 50000; mkyaml big.yaml big.pgm
mkpgm short.pgm 40000 40000 1000; mkyaml short.yaml short.pgm
mkpgm trail.pgm 10 10 110; mkyaml trail.yaml trail.pgm
mkpgm ok.pgm 10 10 100; mkyaml ok.yaml ok.pgm
printf 'P2\n3 3\n255\n1 2 3 4 5 6 7 8 9 junk\n' >"$IN/p2trail.pgm"; mkyaml p2trail.yaml p2trail.pgm
printf 'P2\n3 3\n255\n1 2 3 4 5 6 7 8\n' >"$IN/p2short.pgm"; mkyaml p2short.yaml p2short.pgm
printf 'P2\n3 3\n7\n1 2 3 4 5 6 7 8 9\n' >"$IN/p2max.pgm"; mkyaml p2max.yaml p2max.pgm
printf 'P5\n0 3\n255\n' >"$IN/zero.pgm"; mkyaml zero.yaml zero.pgm
printf 'P5\n3 3\n70000\n' >"$IN/maxval.pgm"; mkyaml maxval.yaml maxval.pgm
printf 'P5\n3 3 255\n' >"$IN/nosep.pgm"; mkyaml nosep.yaml nosep.pgm
printf 'P5\n99999999999 3\n255\n' >"$IN/wide.pgm"; mkyaml wide.yaml wide.pgm
printf 'P7\n\x1b[31mred\x07\n' >"$IN/esc.pgm"; mkyaml esc.yaml esc.pgm
# A PNG whose IHDR declares 1,000,000 x 1,000,000 pixels, and a truncated PNG.
python3 - "$IN" <<'PY'
import struct, zlib, sys
d = sys.argv[1]
def chunk(t, b): return struct.pack('>I', len(b)) + t + b + struct.pack('>I', zlib.crc32(t + b) & 0xffffffff)
sig = b'\x89PNG\r\n\x1a\n'
open(d + '/huge.png', 'wb').write(sig + chunk(b'IHDR', struct.pack('>IIBBBBB', 1000000, 1000000, 8, 0, 0, 0, 0)) + chunk(b'IDAT', zlib.compress(b'\0' * 1000)) + chunk(b'IEND', b''))
open(d + '/big.png', 'wb').write(sig + chunk(b'IHDR', struct.pack('>IIBBBBB', 40000, 40000, 8, 6, 0, 0, 0)) + chunk(b'IDAT', zlib.compress(b'\0' * 1000)) + chunk(b'IEND', b''))
ok = sig + chunk(b'IHDR', struct.pack('>IIBBBBB', 4, 4, 8, 0, 0, 0, 0)) + chunk(b'IDAT', zlib.compress(b'\0\0\0\0\0' * 4)) + chunk(b'IEND', b'')
open(d + '/trunc.png', 'wb').write(ok[:40])
open(d + '/badcrc.png', 'wb').write(ok[:20] + b'\xff' + ok[21:])
open(d + '/garbage.bin', 'wb').write(bytes(range(256)) * 4)
PY
for p in huge big trunc badcrc; do mkyaml $p-png.yaml $p.png; done
printf 'resolution: 0.05\n' >"$IN/noimage.yaml"
printf 'image: ok.pgm\nresolution: -1\n' >"$IN/negres.yaml"
printf 'image: ok.pgm\nresolution: 0.05\nresolution: 0.1\n' >"$IN/dupres.yaml"
printf 'image: ok.pgm\nresolution: 0.05\nfrob: 1\n' >"$IN/unknownkey.yaml"
printf 'image: ok.pgm\nresolution: .nan\n' >"$IN/nanres.yaml"
printf 'image: ok.pgm\nresolution: 0.05\norigin: [1, 2]\n' >"$IN/origin2.yaml"
printf 'image: ok.pgm\nresolution: 0.05\nfree_thresh: 0.9\noccupied_thresh: 0.1\n' >"$IN/thresh.yaml"
printf 'image: nosuch.pgm\nresolution: 0.05\n' >"$IN/missingimg.yaml"
printf 'image: [unclosed\n' >"$IN/badsyntax.yaml"
printf 'image: garbage.bin\nresolution: 0.05\n' >"$IN/garbageimg.yaml"
: >"$IN/empty.yaml"

# ---- map_server YAML + PGM/PNG (read through `world info`) -----------------
for c in huge:"memory|truncated" big:"memory|truncated" short:"truncated" trail:"unexpected bytes after" \
         p2trail:"unexpected data after" p2short:"truncated or malformed PGM raster" p2max:"exceeds maxval" zero:"must be > 0" \
         maxval:"maxval" nosep:"malformed|truncated" wide:"too large" esc:"not a readable image" \
         huge-png:"memory" big-png:"memory" trunc-png:"corrupt PNG" badcrc-png:"corrupt PNG|memory" \
         noimage:"missing key 'image'|unknown key 'resolution'" negres:"resolution" dupres:"duplicate|resolution" \
         unknownkey:"unknown key 'frob'" nanres:"resolution" origin2:"origin" thresh:"thresh" \
         missingimg:"does not exist" badsyntax:"invalid YAML" garbageimg:"not a readable image" \
         empty:"yaml"; do
  hostile map_server "${c#*:}" "$ANNLOC" world render "$IN/${c%%:*}.yaml" -o "$OUT/w.png"
done

# ---- world files -----------------------------------------------------------
wf() { printf '%b' "$2" >"$IN/$1"; cp "$IN/ok.pgm" "$IN/wok.pgm" 2>/dev/null; }
base='map:\n  image: wok.pgm\n  size: [0.5, 0.5]\n'
wf far.yaml "${base}items:\n  - {name: box, pose: [5000, 0, 0], size: [0.1, 0.1]}\n"
wf dupkey.yaml "${base}name: a\nname: b\n"
wf badkey.yaml "${base}colour: red\n"
wf nomap.yaml "name: x\n"
wf negradius.yaml "${base}items:\n  - {name: c, pose: [0.2, 0.2, 0], radius: -1}\n"
wf bothshape.yaml "${base}items:\n  - {name: c, pose: [0.2, 0.2, 0], radius: 1, size: [1, 1]}\n"
wf nanpose.yaml "${base}items:\n  - {name: c, pose: [.nan, 0.2, 0], radius: 0.1}\n"
wf badlaser.yaml "${base}laser:\n  beams: 0\n"
wf badrobot.yaml "${base}robot:\n  radius: -3\n"
wf nonsquare.yaml "map:\n  image: wok.pgm\n  size: [0.5, 1.0]\n"
wf notmap.yaml "- 1\n- 2\n"
for c in far:"outside the map" dupkey:"duplicate key" badkey:"unknown key 'colour'" nomap:"missing key 'map'" \
         negradius:"radius" bothshape:"radius|size" nanpose:"finite|number" badlaser:"beams" \
         badrobot:"radius" nonsquare:"non-square" notmap:"not a world file"; do
  hostile world "${c#*:}" "$ANNLOC" world render "$IN/${c%%:*}.yaml" -o "$OUT/w.png"
done
hostile world "unknown world" "$ANNLOC" world render nosuchworld -o "$OUT/w.png"

# ---- CARMEN logs (read through `annloc map`) --------------------------------
ODOMLINE='ODOM 0 0 0 0 0 0 1.0 h 1.0'
RL() { printf 'ROBOTLASER1 0 -1.5708 %s 0.0174533 8 0.01 0 3 1 1 1 0 0 0 0 0 0 0 0 0 0 0 0 1.0 h 1.0\n' "$1"; }
cl() { printf '%b' "$2" >"$IN/$1"; }
cl flaser_count.log "FLASER 5 1 2 3 0 0 0 0 0 0 1 h 1\n"
cl flaser_nan.log "FLASER 3 1 nan 3 0 0 0 0 0 0 1 h 1\n"
cl flaser_neg.log "FLASER 3 1 -2 3 0 0 0 0 0 0 1 h 1\n"
cl flaser_huge.log "FLASER 999999999 1\n"
cl odom_short.log "ODOM 1 2 3\n"
cl truepos_far.log "TRUEPOS 0 0 0 0 0 0 1 h 1\nFLASER 3 1 2 3 0 0 0 0 0 0 1 h 1\nTRUEPOS 5000 0 0 5000 0 0 2 h 2\nFLASER 3 1 2 3 5000 0 0 5000 0 0 2 h 2\n"
cl garbage.log "\x01\x02\x1b[2J\x7fELF\xff\xfe\n"
cl lowercase.log "flaser 3 1 1 1 0 0 0 0 0 0 1 h 1\n"
RL 0 >"$IN/fov0.log"
RL 9 >"$IN/fov9.log"
RL 3.0 >"$IN/fovmismatch.log"
cl param_bad.log "PARAM a\n"
cl neff.log "NEFF\n"
cl empty.log ""
cl comments.log "# just a comment\n"
cl stamp_nan.log "FLASER 3 1 1 1 0 0 0 0 0 0 nan h 1\n"
printf 'FLASER 3 1 1 1 0 0 0 0 0 0 1 h 1\n' | gzip -c | head -c 20 >"$IN/trunc.log.gz"
printf '\x1f\x8b\x08\x00garbage-after-magic' >"$IN/badgz.log.gz"
python3 - "$IN/longline.log" <<'PY'
import sys
with open(sys.argv[1], 'w') as f: f.write('FLASER ' + '1 ' * (9 << 20) + '\n')
PY
# 1.2 GB of comment lines in a 1 MB gzip, read in 600 MB of address space:
# streamed line by line; the log has no scans, which is the error.
python3 - "$IN/bomb.log.gz" <<'PY'
import gzip, sys
line = b'# ' + b'x' * 1021 + b'\n'
block = line * 1024
with gzip.open(sys.argv[1], 'wb', compresslevel=9) as f:
    for _ in range(1200): f.write(block)
PY
for c in flaser_count:"expected 16 fields" flaser_nan:"not finite|not a number" flaser_neg:"negative range" \
         flaser_huge:"not a count" odom_short:"expected 10 fields" truepos_far:"cells|memory|image|pixels" \
         garbage:"not a CARMEN message" lowercase:"not a CARMEN message" fov0:"field_of_view" \
         fov9:"field_of_view" fovmismatch:"does not match" param_bad:"PARAM: expected" neff:"NEFF: missing" \
         empty:"no front laser scans" comments:"no front laser scans" stamp_nan:"not a number|not finite" \
         trunc.log.gz:"truncated|corrupt" badgz.log.gz:"corrupt|truncated|no front laser scans" \
         longline:"longer than" bomb.log.gz:"no front laser scans"; do
  f=${c%%:*}; case $f in *.gz) ;; *) f=$f.log ;; esac
  CASE_VMEM_KB=; [ "$f" = bomb.log.gz ] && CASE_VMEM_KB=600000
  hostile carmen "${c#*:}" "$ANNLOC" map "$IN/$f" -o "$OUT/m.yaml"
done
CASE_VMEM_KB=
hostile carmen "not a regular file" "$ANNLOC" map /dev/zero -o "$OUT/m.yaml"
hostile carmen "no such file|cannot read" "$ANNLOC" map "$IN/nosuch.log" -o "$OUT/m.yaml"

# ---- FANN .data / .net --------------------------------------------------------
printf '2 2 1\n1 2\n1\n3\n' >"$IN/short.data"
printf '1 2 1\n1 nan\n1\n' >"$IN/nan.data"
printf '99999999999 2 1\n' >"$IN/count.data"
printf '1 0 1\n\n1\n' >"$IN/zeroin.data"
printf '1 2 1\n1 2\n1\n' >"$IN/ok.data"
printf 'FANN_FLO_2.1\nnum_layers=3\n' >"$IN/trunc.net"
printf 'garbage\x1b[31m\n' >"$IN/garbage.net"
for c in short:"" nan:"" count:"" zeroin:""; do
  hostile fann_data "${c#*:}" "$ANNLOC" nn train "$IN/${c%%:*}.data" -o "$OUT/n.net"
done
for c in trunc garbage; do hostile fann_net "" "$ANNLOC" nn info "$IN/$c.net"; done
hostile fann_net "" "$ANNLOC" nn run "$IN/garbage.net" "$IN/ok.data"

# ---- experiment configs and --set ----------------------------------------------
printf 'epochs: 5\nepochs: 6\n' >"$IN/dup.yaml"
: >"$IN/emptycfg.yaml"
printf -- '- 1\n- 2\n' >"$IN/list.yaml"
printf 'a: [1, 2\n' >"$IN/syntax.yaml"
printf 'frobnicate: 1\n' >"$IN/unknown.yaml"
hostile config "duplicate key 'epochs'" "$ANNLOC" experiment rotation --config "$IN/dup.yaml" -o "$OUT/r"
hostile config "empty" "$ANNLOC" experiment rotation --config "$IN/emptycfg.yaml" -o "$OUT/r"
hostile config "mapping" "$ANNLOC" experiment rotation --config "$IN/list.yaml" -o "$OUT/r"
hostile config "" "$ANNLOC" experiment rotation --config "$IN/syntax.yaml" -o "$OUT/r"
hostile config "frobnicate" "$ANNLOC" experiment rotation --config "$IN/unknown.yaml" -o "$OUT/r"
hostile config "not a regular file|directory" "$ANNLOC" experiment rotation --config "$IN" -o "$OUT/r"
hostile config "no such file|cannot read" "$ANNLOC" experiment rotation --config "$IN/nosuch.yaml" -o "$OUT/r"
hostile config "key=value" "$ANNLOC" experiment rotation --set novalue -o "$OUT/r"
hostile config "" "$ANNLOC" experiment rotation --set 'a=[1' -o "$OUT/r"
hostile config "empty key" "$ANNLOC" experiment rotation --set 'a..b=1' -o "$OUT/r"
hostile config "" "$ANNLOC" experiment rotation --set 'frob=1' -o "$OUT/r"

# ---- flags: counts, durations, spacings, seeds, commands --------------------------
hostile flags "--count.*memory" "$ANNLOC" collect arena --pattern random --count 100000000 -o "$OUT/d.ds"
hostile flags "--spacing.*memory" "$ANNLOC" collect arena --pattern grid --spacing 0.001 -o "$OUT/d.ds"
hostile flags "--duration.*memory" "$ANNLOC" drive arena --path loop --duration 9000000 -o "$OUT/d.log"
hostile flags "--count.*memory" "$ANNLOC" --max-memory 1 collect arena --pattern random --count 100000 -o "$OUT/d.ds"
hostile flags "--max-memory" "$ANNLOC" --max-memory 0 world render arena -o "$OUT/w.png"
hostile flags "seed" "$ANNLOC" collect arena --pattern random --seed -1 -o "$OUT/d.ds"
hostile flags "seed" "$ANNLOC" collect arena --pattern random --seed 18446744073709551616 -o "$OUT/d.ds"
hostile flags "seed" "$ANNLOC" drive arena --path loop --seed 1x -o "$OUT/d.log"
hostile flags "seed" "$ANNLOC" scan arena --pose 5 5 0 --seed -5
hostile flags "unknown command 'frobnicate'" "$ANNLOC" frobnicate
hostile flags "unknown command 'frob'" "$ANNLOC" nn frob
hostile flags "--beams" "$ANNLOC" collect arena --pattern random --beams 0 -o "$OUT/d.ds"
hostile flags "--count" "$ANNLOC" collect arena --pattern grid --count 5 -o "$OUT/d.ds"
hostile flags "--scale" "$ANNLOC" world render arena --scale 100 -o "$OUT/w.png"
hostile flags "room" "$ANNLOC" collect arena --pattern random --count 5 --target room -o "$OUT/d.ds" --fann "$OUT/d.data"

# ---- outputs -----------------------------------------------------------------------
"$ANNLOC" drive arena --path loop --duration 5 -o "$IN/run.log" 2>/dev/null
cp worlds/arena.yaml "$IN/arena.yaml"; mkdir -p "$IN/arena"; cp worlds/arena/arena.pgm "$IN/arena/"
mkfifo "$OUT/../fifo" 2>/dev/null
hostile outputs "is the input" "$ANNLOC" drive "$IN/arena.yaml" --path loop --duration 5 -o "$IN/arena.yaml"
hostile outputs "same file" "$ANNLOC" collect arena --pattern random --count 5 -o "$OUT/f" --fann "$OUT/f"
hostile outputs "is the input" "$ANNLOC" nn train "$IN/ok.data" -o "$IN/ok.data"
cp "$(dirname "$0")/../../fuzz/corpus/fann_net/small.net" "$IN/small.net"
hostile outputs "is the input" "$ANNLOC" nn run "$IN/small.net" "$IN/ok.data" -o "$IN/ok.data"
ln -sf ok.data "$IN/link.data"
hostile outputs "is the input" "$ANNLOC" nn train "$IN/ok.data" -o "$IN/link.data"
hostile outputs "is the input|not a directory" "$ANNLOC" replay "$IN/run.log" --world arena -o "$IN/run.log"
hostile outputs "character device" "$ANNLOC" drive arena --path loop --duration 5 -o /dev/null
hostile outputs "directory" "$ANNLOC" drive arena --path loop --duration 5 -o "$IN"
hostile outputs "FIFO" "$ANNLOC" world render arena -o "$SCRATCH/fifo"
hostile outputs "cannot create directory|cannot write|Not a directory" "$ANNLOC" drive arena --path loop --duration 5 -o "$IN/run.log/sub/x.log"
hostile outputs "cannot write|Permission denied|No such file" "$ANNLOC" drive arena --path loop --duration 5 -o /proc/annloc-x.log
hostile outputs "map_server .yaml" "$ANNLOC" map "$IN/run.log" -o "$OUT/m.pgm"

# ---- ROS bags (when annloc has the bag commands) -----------------------------
BAG=$(dirname "$0")/../../fuzz/corpus/rosbag/newstyle.bag
if "$ANNLOC" bag info "$BAG" >/dev/null 2>&1; then
  head -c 3000 "$BAG" >"$IN/trunc.bag"
  python3 -c 'import sys; b = bytearray(open(sys.argv[1], "rb").read()); b[13:17] = (0x7fffffff).to_bytes(4, "little"); open(sys.argv[2], "wb").write(b)' "$BAG" "$IN/bighdr.bag"
  cp "$(dirname "$0")"/../../fuzz/regressions/rosbag/crash-1d7efd09c4f53837d4fae09f0012e018d9b9c583 "$IN/badfield.bag"
  for c in trunc:"trunc.bag.*exceeds" bighdr:"bighdr.bag.*header length 2147483647 exceeds" badfield:"badfield.bag.*not a valid ROS bag"; do
    hostile rosbag "${c#*:}" "$ANNLOC" bag to-carmen "$IN/${c%%:*}.bag" -o "$OUT/b.log"
  done
  hostile rosbag "trunc.bag.*not a valid ROS bag" "$ANNLOC" bag info "$IN/trunc.bag"
fi

for k in "${!COUNT[@]}"; do echo "hostile inputs: $k ${COUNT[$k]}"; done | sort
total=0; for k in "${!COUNT[@]}"; do total=$((total + COUNT[$k])); done
echo "hostile inputs: total $total"
finish
