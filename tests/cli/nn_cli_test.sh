#!/usr/bin/env bash
# End-to-end test of `annloc nn train|test|run|info`.
# Usage: nn_cli_test.sh /path/to/annloc
# Registered by tests/CMakeLists.txt as:
#   add_test(NAME cli.nn COMMAND bash ${PROJECT_SOURCE_DIR}/tests/cli/nn_cli_test.sh
#            $<TARGET_FILE:annloc>)
# Exits non-zero with a message on the first failed check.
set -uo pipefail

ANNLOC=${1:?usage: nn_cli_test.sh ANNLOC_BINARY}
WORK=$(mktemp -d "${TMPDIR:-/tmp}/annloc_nn_cli.XXXXXX")
trap 'rm -rf "$WORK"' EXIT
cd "$WORK"

fail() { echo "FAIL: $*" >&2; exit 1; }
pass() { echo "ok: $*"; }
# run EXPECTED_RC CMD...: runs CMD with stdout/stderr captured in out/err.
run() {
  local want=$1; shift
  "$@" >out 2>err
  local rc=$?
  [ "$rc" -eq "$want" ] || { cat err >&2; fail "'$*' exited $rc, expected $want"; }
}

# XOR with +-1 targets (FANN's examples/xor.data), repeated so it trains.
{
  echo "8 2 1"
  for r in 1 2; do
    printf -- '-1 -1 \n-1 \n-1 1 \n1 \n1 -1 \n1 \n1 1 \n-1 \n'
  done
} > xor.data

# --- train ---------------------------------------------------------------
run 0 "$ANNLOC" nn train xor.data -o xor.net --layers 2,4,1 \
  --hidden-activation SIGMOID_SYMMETRIC --output-activation SIGMOID_SYMMETRIC \
  --epochs 300 --seed 3
[ -s xor.net ] || fail "train wrote no network"
head -n1 xor.net | grep -qx 'FANN_FLO_2.1' || fail "network is not FANN_FLO_2.1"
grep -q '^layer_sizes=3 5 2 $' xor.net || fail "layer_sizes line wrong"
grep -qE '^epochs [0-9]+ ' out || fail "train summary missing: $(cat out)"
grep -q 'seed 3' err || fail "seed not logged on stderr"
# Progress line only on a terminal: stderr is a file here, so no redraws.
if grep -q $'\r' err; then fail "progress line drawn although stderr is not a terminal"; fi
[ "$(wc -l < err)" -le 2 ] || fail "unexpected stderr output: $(cat err)"
# MSE curve next to the network: CSV always, PNG with --plot (gnuplot).
[ -s xor.csv ] || fail "no xor.csv curve"
head -n1 xor.csv | grep -q 'epoch' || fail "curve CSV has no header"
# One row per epoch trained (training may stop early at the desired error).
trained=$(sed -nE 's/^epochs ([0-9]+) .*/\1/p' out)
[ -n "$trained" ] && [ "$trained" -ge 1 ] || fail "no epoch count in: $(cat out)"
[ "$(($(wc -l < xor.csv)))" -ge "$trained" ] || fail "curve CSV has fewer than $trained rows"
[ ! -e xor.png ] || fail "xor.png rendered without --plot"
if command -v gnuplot >/dev/null; then
  run 0 "$ANNLOC" nn train xor.data -o xorplot.net --layers 2,4,1 --epochs 20 --plot xorplot.png
  [ -s xorplot.png ] || fail "gnuplot available but no xorplot.png with --plot"
  head -c 8 xorplot.png | od -An -c | grep -q 'P   N   G' || fail "xorplot.png is not a PNG"
fi
pass "train"

# Same seed, same result.
run 0 "$ANNLOC" nn train xor.data -o xor2.net --layers 2,4,1 \
  --hidden-activation SIGMOID_SYMMETRIC --output-activation SIGMOID_SYMMETRIC \
  --epochs 300 --seed 3
cmp -s xor.net xor2.net || fail "same seed gave a different network"
pass "deterministic"

# Mini-batch Adam: batches of 10 of 200 samples of a smooth function
# (20 updates an epoch) fit it; a batch size with another algorithm is a
# one-line error.
python3 - <<'PY' > smooth.data
import math, random
random.seed(1)
print(200, 2, 1)
for _ in range(200):
    a, b = random.uniform(-1, 1), random.uniform(-1, 1)
    print("%.6f %.6f" % (a, b))
    print("%.6f" % (0.5 * math.sin(2 * a) * b))
PY
run 0 "$ANNLOC" nn train smooth.data -o smooth.net --layers 2,8,1 \
  --hidden-activation SIGMOID_SYMMETRIC --output-activation LINEAR \
  --algorithm adam --batch-size 10 --learning-rate 0.01 --epochs 300 --seed 3
run 0 "$ANNLOC" nn test smooth.net smooth.data --json
python3 -c 'import json,sys; r=json.load(open(sys.argv[1])); assert r["mse"] < 0.002, r' out \
  || fail "mini-batch adam did not fit the function: $(cat out)"
run 2 "$ANNLOC" nn train xor.data -o bad.net --algorithm rprop --batch-size 4
grep -q 'batch_size' err || fail "batch size with rprop: $(cat err)"
[ "$(wc -l < err)" -eq 1 ] || fail "batch size error is not one line: $(cat err)"
[ ! -e bad.net ] || fail "bad options wrote a network"
run 2 "$ANNLOC" nn train xor.data -o bad.net --algorithm adam --learning-rate -0.1
grep -q -- '--learning-rate' err || fail "negative learning rate: $(cat err)"
[ ! -e bad.net ] || fail "a negative learning rate wrote a network"
pass "mini-batch adam"

# --- test --json -----------------------------------------------------------
run 0 "$ANNLOC" nn test xor.net xor.data --json
python3 - out <<'PY' || fail "test --json output is not the expected JSON: $(cat out)"
import json, sys
r = json.load(open(sys.argv[1]))
assert set(r) >= {"mse_fann", "mse", "bit_fail"}, r
assert 0 <= r["mse_fann"] < 0.05 and abs(r["mse"] - 4 * r["mse_fann"]) < 1e-6 + 1e-4 * r["mse"], r
assert r["bit_fail"] == 0, r
PY
run 0 "$ANNLOC" nn test xor.net xor.data
grep -q 'MSE (conventional)' out || fail "plain test output"
pass "test"

# --- run -o ------------------------------------------------------------------
run 0 "$ANNLOC" nn run xor.net xor.data -o outputs.txt
[ "$(wc -l < outputs.txt)" -eq 8 ] || fail "run wrote $(wc -l < outputs.txt) lines, expected 8"
python3 - outputs.txt <<'PY' || fail "run outputs do not solve XOR: $(cat outputs.txt)"
import sys
ys = [float(l) for l in open(sys.argv[1])]
want = [-1, 1, 1, -1] * 2
assert all(abs(y - t) < 0.5 for y, t in zip(ys, want)), ys
PY
pass "run"

# --- info --------------------------------------------------------------------
run 0 "$ANNLOC" nn info xor.net
grep -q '^layers: 2 4 1$' out || fail "info: $(cat out)"
grep -q 'SIGMOID_SYMMETRIC' out || fail "info lacks the activation"
pass "info"

# --- --init NET --epochs 0 saves back byte-identically (FANN-written net) ----
cat > fann_xor.net <<'NET'
FANN_FLO_2.1
num_layers=3
learning_rate=0.700000
connection_rate=1.000000
network_type=0
learning_momentum=0.000000
training_algorithm=2
train_error_function=1
train_stop_function=0
cascade_output_change_fraction=0.010000
quickprop_decay=-0.000100
quickprop_mu=1.750000
rprop_increase_factor=1.200000
rprop_decrease_factor=0.500000
rprop_delta_min=0.000000
rprop_delta_max=50.000000
rprop_delta_zero=0.100000
cascade_output_stagnation_epochs=12
cascade_candidate_change_fraction=0.010000
cascade_candidate_stagnation_epochs=12
cascade_max_out_epochs=150
cascade_min_out_epochs=50
cascade_max_cand_epochs=150
cascade_min_cand_epochs=50
cascade_num_candidate_groups=2
bit_fail_limit=3.49999994039535522461e-01
cascade_candidate_limit=1.00000000000000000000e+03
cascade_weight_multiplier=4.00000005960464477539e-01
cascade_activation_functions_count=10
cascade_activation_functions=3 5 7 8 10 11 14 15 16 17 
cascade_activation_steepnesses_count=4
cascade_activation_steepnesses=2.50000000000000000000e-01 5.00000000000000000000e-01 7.50000000000000000000e-01 1.00000000000000000000e+00 
layer_sizes=3 4 2 
scale_included=0
neurons (num_inputs, activation_function, activation_steepness)=(0, 0, 0.00000000000000000000e+00) (0, 0, 0.00000000000000000000e+00) (0, 0, 0.00000000000000000000e+00) (3, 5, 5.00000000000000000000e-01) (3, 5, 5.00000000000000000000e-01) (3, 5, 5.00000000000000000000e-01) (0, 5, 0.00000000000000000000e+00) (4, 5, 5.00000000000000000000e-01) (0, 5, 0.00000000000000000000e+00) 
connections (connected_to_neuron, weight)=(0, -1.75386041402816772461e-01) (1, 1.53192847967147827148e-01) (2, -2.08592861890792846680e-01) (0, 7.32337415218353271484e-01) (1, 6.89093112945556640625e-01) (2, 4.12257015705108642578e-02) (0, -3.50883044302463531494e-02) (1, 2.74804502725601196289e-01) (2, 3.79851132631301879883e-01) (3, 3.24504822492599487305e-01) (4, -2.22014561295509338379e-02) (5, -1.93643838167190551758e-01) (6, 1.50772064924240112305e-01) 
NET
head -c 4 fann_xor.net | grep -q FANN || fail "fixture broken"
printf '4 2 1\n-1 -1 \n-1 \n-1 1 \n1 \n1 -1 \n1 \n1 1 \n-1 \n' > xor4.data
run 0 "$ANNLOC" nn train xor4.data --init fann_xor.net --epochs 0 -o saved.net
cmp fann_xor.net saved.net || fail "--init --epochs 0 did not save the FANN net byte-identically"
run 0 "$ANNLOC" nn train xor.data --init xor.net --epochs 0 -o saved2.net
cmp xor.net saved2.net || fail "--init --epochs 0 did not save annloc's net byte-identically"
pass "init/epochs 0 round trip"

# --- run --scaling auto|off on a net with stored scaling -----------------------
# The FANN net above with per-column scaling: auto must equal descaling the
# raw run of the scaled inputs (fann_scale_input, fann_run,
# fann_descale_output); off must equal the unscaled net's raw outputs.
python3 - fann_xor.net > scaled.net <<'PY'
import sys
t = open(sys.argv[1]).read()
t = t.replace("scale_included=0\n", "scale_included=1\n"
  "scale_mean_in=0.500000 -0.250000 \nscale_deviation_in=2.000000 0.500000 \n"
  "scale_new_min_in=-1.000000 -1.000000 \nscale_factor_in=1.000000 1.000000 \n"
  "scale_mean_out=3.000000 \nscale_deviation_out=4.000000 \n"
  "scale_new_min_out=-1.000000 \nscale_factor_out=1.000000 \n")
sys.stdout.write(t)
PY
run 0 "$ANNLOC" nn run fann_xor.net xor4.data -o raw.txt --scaling off
run 0 "$ANNLOC" nn run scaled.net xor4.data -o off.txt --scaling off
cmp raw.txt off.txt || fail "--scaling off applied the stored scaling"
run 0 "$ANNLOC" nn run scaled.net xor4.data -o auto.txt
run 0 "$ANNLOC" nn run scaled.net xor4.data -o auto2.txt --scaling auto
cmp auto.txt auto2.txt || fail "--scaling auto is not the default"
# Scale the inputs by hand, run raw, descale: must be auto's outputs.
python3 - xor4.data > xor4_scaled.data <<'PY'
import sys
v = open(sys.argv[1]).read().split()
n = int(v[0]); print(v[0], v[1], v[2]); k = 3
mean, dev = [0.5, -0.25], [2.0, 0.5]
for _ in range(n):
    x = [float(v[k]), float(v[k + 1])]; k += 2
    print(" ".join("%.9g" % (((x[j] - mean[j]) / dev[j] + 1) * 1 - 1) for j in range(2)))
    print(v[k]); k += 1
PY
run 0 "$ANNLOC" nn run fann_xor.net xor4_scaled.data -o manual.txt --scaling off
python3 - auto.txt manual.txt <<'PY' || fail "--scaling auto is not scale/run/descale"
import sys
a = [float(l) for l in open(sys.argv[1])]
m = [((float(l) + 1) / 1 - 1) * 4 + 3 for l in open(sys.argv[2])]
assert len(a) == 4 and all(abs(x - y) < 1e-5 for x, y in zip(a, m)), (a, m)
assert max(abs(x - y) for x, y in zip(a, [float(l) for l in open("off.txt")])) > 0.1
PY
run 2 "$ANNLOC" nn run scaled.net xor4.data -o never.txt --scaling maybe
grep -q -- '--scaling' err || fail "bad --scaling value: $(cat err)"
[ ! -e never.txt ] || fail "bad --scaling wrote output"
run 0 "$ANNLOC" nn run --help
grep -q 'auto (default)' out || fail "--help does not document the --scaling default"
pass "run --scaling"

# --- fixed point: export, run, test ------------------------------------------
run 0 "$ANNLOC" nn export fann_xor.net --fixed -o fix.net
grep -qx 'decimal point 14' out || fail "fixed export: decimal point: $(cat out)"
head -n2 fix.net | tr '\n' ' ' | grep -q '^FANN_FIX_2.0 decimal_point=14 ' || fail "fixed header"
# fann_save_to_fixed's weights for this net (FANN 2.2 output, reference file).
grep -q '(0, -2874) (1, 2510) (2, -3418) (0, 11999)' fix.net || fail "fixed weights differ"
grep -q '^bit_fail_limit=5734$' fix.net || fail "fixed bit_fail_limit"
run 0 "$ANNLOC" nn export xor4.data --fixed --decimal-point 14 -o fix.data
[ "$(sed -n 2p fix.data)" = "-16384 -16384 " ] || fail "fixed data: $(cat fix.data)"
run 0 "$ANNLOC" nn run fix.net fix.data -o fix.out
[ "$(wc -l < fix.out)" -eq 4 ] || fail "fixed run: $(cat fix.out)"
grep -qvE '^-?[0-9]+$' fix.out && fail "fixed run printed non-integers: $(cat fix.out)"
run 0 "$ANNLOC" nn test fix.net fix.data --json
python3 -c 'import json,sys; r=json.load(open(sys.argv[1])); assert r["decimal_point"]==14 and r["mse_fann"]>0, r' out \
  || fail "fixed test: $(cat out)"
run 2 "$ANNLOC" nn export xor4.data --fixed -o never.data
grep -q -- '--decimal-point' err || fail "data export without decimal point: $(cat err)"
[ ! -e never.data ] || fail "failed export wrote a file"
# A function libfixedfann cannot run is refused by name.
sed 's/(3, 5, 5.0/(3, 10, 5.0/' fann_xor.net > elliot.net
run 2 "$ANNLOC" nn export elliot.net --fixed -o never.net
grep -q 'ELLIOT' err || fail "ELLIOT not named: $(cat err)"
[ ! -e never.net ] || fail "refused export wrote a file"
# ... and so is a fixed-point file holding one (COS: 2.2's fixed fann_run
# has no case for it and leaves the neurons without a value).
sed 's/(3, 5, 8192)/(3, 17, 8192)/g' fix.net > cosfix.net
run 2 "$ANNLOC" nn run cosfix.net fix.data -o never.txt
grep -q '^annloc: error: cosfix.net:.* COS' err || fail "COS fixed net not refused by name: $(cat err)"
[ ! -e never.txt ] || fail "refused fixed run wrote a file"
run 0 "$ANNLOC" nn info fix.net --json
python3 - out <<'PY' || fail "info --json on a fixed net: $(cat out)"
import json, sys
j = json.load(open(sys.argv[1]))
assert j["decimal_point"] == 14 and j["layers"] == [2, 3, 1] and j["connections"] == 13, j
assert j["neuron_layers"][0]["activations"] == ["SIGMOID_SYMMETRIC"] * 3
assert j["neuron_layers"][1]["steepnesses"] == [0.5], j
PY
sed 's/(0, -2874)/(0, x)/' fix.net > badfix.net
run 2 "$ANNLOC" nn run badfix.net fix.data -o never.txt
grep -q '^annloc: error: badfix.net:' err || fail "malformed fixed net: $(cat err)"
pass "fixed point"

# --- cascade training ----------------------------------------------------------
run 0 "$ANNLOC" nn train smooth.data --algorithm cascade --max-neurons 4 --desired-error 0.0001 \
  --output-activation SIGMOID_SYMMETRIC --neurons-between-reports 2 -o cascade.net --seed 2
grep -q '^network_type=1$' cascade.net || fail "cascade net is not a shortcut net"
grep -q '^layer_sizes=3 1 1 1 1 1 $' cascade.net || fail "cascade layers: $(grep layer_sizes cascade.net)"
# FANN reports before adding neuron i when i % K == 0, i == 1 or i == max:
# with K = 2 and 4 neurons after 0, 1 and 3 neurons.
[ "$(grep -oE '^neurons [0-9]+' out | tr '\n' ,)" = "neurons 0,neurons 1,neurons 3," ] \
  || fail "cascade reports (every 2 neurons): $(cat out)"
grep -qE '^cascade: 4 hidden neurons ' out || fail "cascade summary: $(cat out)"
run 0 "$ANNLOC" nn info cascade.net --json
python3 - out <<'PY' || fail "info --json on the cascade net: $(cat out)"
import json, sys
j = json.load(open(sys.argv[1]))
assert j["type"] == "shortcut" and j["layers"] == [2, 1, 1, 1, 1, 1], j["layers"]
assert len(j["neuron_layers"]) == 5 and j["neuron_layers"][-1]["activations"] == ["SIGMOID_SYMMETRIC"]
p = j["parameters"]
assert p["cascade_max_out_epochs"] == 150 and p["cascade_num_candidate_groups"] == 2, p
assert p["cascade_activation_functions"][0] == "SIGMOID" and len(p["cascade_activation_steepnesses"]) == 4
PY
run 0 "$ANNLOC" nn test cascade.net smooth.data --json
python3 -c 'import json,sys; r=json.load(open(sys.argv[1])); assert r["mse"] < 0.01, r' out \
  || fail "cascade did not fit the smooth function: $(cat out)"
# The cascade parameters come from the network file (--init), as in FANN:
# one candidate function and steepness, one group, few epochs.
run 0 "$ANNLOC" nn train smooth.data --algorithm cascade --max-neurons 0 -o start.net \
  --output-activation SIGMOID_SYMMETRIC
sed -e 's/^cascade_activation_functions_count=.*/cascade_activation_functions_count=1/' \
    -e 's/^cascade_activation_functions=.*/cascade_activation_functions=5 /' \
    -e 's/^cascade_activation_steepnesses_count=.*/cascade_activation_steepnesses_count=1/' \
    -e 's/^cascade_activation_steepnesses=.*/cascade_activation_steepnesses=7.50000000000000000000e-01 /' \
    -e 's/^cascade_num_candidate_groups=.*/cascade_num_candidate_groups=1/' \
    -e 's/^cascade_max_cand_epochs=.*/cascade_max_cand_epochs=20/' \
    -e 's/^cascade_min_cand_epochs=.*/cascade_min_cand_epochs=5/' start.net > start2.net
run 0 "$ANNLOC" nn train smooth.data --algorithm cascade --init start2.net --max-neurons 2 \
  --neurons-between-reports 0 -o custom.net
grep -q '^cascade_max_cand_epochs=20$' custom.net || fail "cascade parameters not kept in the net"
[ "$(grep -o '(3, 5, 7.50000000000000000000e-01)' custom.net | wc -l)" -eq 1 ] \
  && [ "$(grep -o '(4, 5, 7.50000000000000000000e-01)' custom.net | wc -l)" -eq 1 ] \
  || fail "hidden neurons are not the file's only candidate (SIGMOID_SYMMETRIC, 0.75): $(grep ^neurons custom.net)"
run 2 "$ANNLOC" nn train smooth.data --algorithm cascade --layers 2,3,1 -o never.net
grep -q -- '--layers' err || fail "cascade with --layers: $(cat err)"
[ ! -e never.net ] || fail "refused cascade wrote a network"
pass "cascade"

# --- cascade training algorithms: RPROP, QUICKPROP, SARPROP; stored in the net --
for alg in rprop:2 quickprop:3 sarprop:4; do
  name=${alg%:*}; code=${alg#*:}
  run 0 "$ANNLOC" nn train smooth.data --algorithm cascade --training-algorithm "$name" \
    --max-neurons 2 --neurons-between-reports 0 --output-activation SIGMOID_SYMMETRIC \
    -o "alg_$name.net" --seed 2
  grep -q "^training_algorithm=$code\$" "alg_$name.net" || fail "$name not stored: $(grep ^training_algorithm "alg_$name.net")"
  grep -q '^layer_sizes=3 1 1 1 $' "alg_$name.net" || fail "$name cascade layers: $(grep layer_sizes "alg_$name.net")"
  run 0 "$ANNLOC" nn info "alg_$name.net" --json
  python3 -c 'import json,sys; p=json.load(open(sys.argv[1]))["parameters"]; assert p["training_algorithm"] == int(sys.argv[2]) and p["training_algorithm_name"] == sys.argv[3], p' \
    out "$code" "$name" || fail "info --json: training_algorithm of $name: $(cat out)"
done
# Each algorithm trains differently from the same start and seed.
! cmp -s alg_rprop.net alg_quickprop.net && ! cmp -s alg_rprop.net alg_sarprop.net \
  && ! cmp -s alg_quickprop.net alg_sarprop.net || fail "the cascade algorithms gave the same network"
# Without the flag the --init network's stored algorithm is used (read as FANN reads it).
run 0 "$ANNLOC" nn train smooth.data --algorithm cascade --max-neurons 0 -o start_sar.net \
  --output-activation SIGMOID_SYMMETRIC --training-algorithm sarprop --seed 2
run 0 "$ANNLOC" nn train smooth.data --algorithm cascade --init start_sar.net --max-neurons 2 \
  --neurons-between-reports 0 -o init_sar.net --seed 2
grep -q '^training_algorithm=4$' init_sar.net || fail "--init's SARPROP not kept"
grep -q 'cascade (sarprop)' err || fail "--init's SARPROP not used: $(cat err)"
# FANN's cascade cannot use BATCH or INCREMENTAL (FANN_E_CANT_USE_TRAIN_ALG): refused by name.
for name in batch incremental; do
  run 2 "$ANNLOC" nn train smooth.data --algorithm cascade --training-algorithm "$name" -o never.net
  grep -q "^annloc: error: --training-algorithm: FANN's cascade cannot use '$name'" err \
    || fail "cascade with $name: $(cat err)"
  [ ! -e never.net ] || fail "refused cascade ($name) wrote a network"
done
sed 's/^training_algorithm=.*/training_algorithm=1/' start_sar.net > start_batch.net
run 2 "$ANNLOC" nn train smooth.data --algorithm cascade --init start_batch.net -o never.net
grep -q '^annloc: error: start_batch.net: .*FANN_TRAIN_BATCH' err || fail "--init BATCH net: $(cat err)"
[ ! -e never.net ] || fail "refused --init BATCH cascade wrote a network"
run 2 "$ANNLOC" nn train smooth.data --algorithm cascade --training-algorithm adam -o never.net
grep -q -- "--training-algorithm: unknown 'adam'" err || fail "cascade with adam: $(cat err)"
pass "cascade training algorithms"

# --- cascade with FANNTool's workflow: test data, log, plot, snapshots ---------
head -n 41 smooth.data | sed '1s/.*/20 2 1/' > cwf_test.data
run 0 "$ANNLOC" nn train smooth.data --algorithm cascade --max-neurons 5 \
  --output-activation SIGMOID_SYMMETRIC --neurons-between-reports 2 --test-data cwf_test.data \
  --log cwf_log.csv --plot cwf_plot.png --save-every 2 -o cwf.net --seed 2
[ "$(head -n1 cwf_log.csv)" = "epoch,neurons,train_mse,test_mse,bit_fail,seconds" ] \
  || fail "cascade log header: $(head -n1 cwf_log.csv)"
# The printed reports keep FANN's rule (before neuron i when i % K == 0,
# i == 1 or i == max: after 0, 1, 3, 4 neurons with K = 2 and 5 neurons, then
# the final one), with the test error.
[ "$(grep -oE '^neurons [0-9]+' out | tr '\n' ,)" = "neurons 0,neurons 1,neurons 3,neurons 4," ] \
  || fail "cascade reports with --log: $(cat out)"
grep -qE '^final  neurons 5 .*test MSE\(FANN\) [0-9.e-]+' out || fail "final report: $(cat out)"
run 0 "$ANNLOC" nn test cwf.net cwf_test.data --json
cp out cwf_test.json
run 0 "$ANNLOC" nn test cwf.net smooth.data --json
python3 - cwf_log.csv cwf_test.json out <<'PY' || fail "cascade log values: $(cat cwf_log.csv)"
import csv, json, sys
rows = list(csv.DictReader(open(sys.argv[1])))
# One row per hidden neuron count 0..5 (each after its output training).
assert [int(r["neurons"]) for r in rows] == list(range(6)), rows
e = [int(r["epoch"]) for r in rows]
assert e == sorted(e) and e[0] >= 1 and len(set(e)) == len(e), e
s = [float(r["seconds"]) for r in rows]
assert s == sorted(s) and s[0] >= 0
tr = [float(r["train_mse"]) for r in rows]
assert tr[-1] < 0.5 * tr[0], tr  # hidden neurons help on tanh(3ab)
# The last row is the written network: its test MSE is nn test's on the
# test data, its train MSE that of the last output epoch (one RPROP step
# before the final weights: close).
test = json.load(open(sys.argv[2]))["mse_fann"]
train = json.load(open(sys.argv[3]))["mse_fann"]
assert abs(float(rows[-1]["test_mse"]) - test) <= 1e-6 * test, (rows[-1], test)
assert abs(tr[-1] - train) <= 0.1 * train, (tr[-1], train)
assert all(float(r["test_mse"]) > 0 for r in rows) and int(rows[-1]["bit_fail"]) >= 0
PY
if command -v gnuplot >/dev/null; then
  head -c 8 cwf_plot.png | od -An -c | grep -q 'P   N   G' || fail "cascade --plot wrote no PNG"
fi
# Snapshots: -o is replaced (by rename, atomically) after neurons 2 and 4,
# then once more at the end.
if command -v strace >/dev/null && strace -o /dev/null true 2>/dev/null; then
  # LeakSanitizer cannot run under ptrace: off for this one traced run.
  ASAN_OPTIONS="${ASAN_OPTIONS:+$ASAN_OPTIONS:}detect_leaks=0" \
  strace -f -e trace=rename,renameat,renameat2 -o snap.trace "$ANNLOC" nn train smooth.data \
    --algorithm cascade --max-neurons 5 --save-every 2 --neurons-between-reports 0 -o snap.net \
    --output-activation SIGMOID_SYMMETRIC \
    --seed 2 >out 2>err || fail "cascade with --save-every under strace: $(cat err)"
  [ "$(grep -c 'rename.*"snap.net"' snap.trace)" -eq 3 ] || fail "snapshots: $(cat snap.trace)"
  cmp -s snap.net cwf.net \
    || fail "the snapshots changed the network"
else
  echo "note: strace unavailable, the snapshot count is not checked"
fi
# The log and the plot's data beside the PNG must not collide.
run 2 "$ANNLOC" nn train smooth.data --algorithm cascade --max-neurons 1 --log same.csv \
  --plot same.png -o never.net
grep -q "are the same file" err || fail "--log onto --plot's data: $(cat err)"
[ ! -e never.net ] || fail "colliding outputs: a network was written"
pass "cascade workflow"

# --- FANNTool's workflow: test data, stop function, snapshots, log, plot -------
head -n 41 smooth.data | sed '1s/.*/20 2 1/' > smooth_test.data
run 0 "$ANNLOC" nn train smooth.data -o wf.net --layers 2,6,1 --hidden-activation SIGMOID_SYMMETRIC \
  --output-activation LINEAR --epochs 40 --test-data smooth_test.data --save-every 10 \
  --log wf_log.csv --plot wf_plot.png --seed 4
[ "$(head -n1 wf_log.csv)" = "epoch,train_mse,test_mse,bit_fail,seconds" ] || fail "log header: $(head -n1 wf_log.csv)"
[ "$(($(wc -l < wf_log.csv) - 1))" -eq 40 ] || fail "log rows: $(wc -l < wf_log.csv)"
python3 - wf_log.csv <<'PY' || fail "log values: $(head -3 wf_log.csv)"
import csv, sys
rows = list(csv.DictReader(open(sys.argv[1])))
assert [int(r["epoch"]) for r in rows] == list(range(1, 41))
assert all(float(r["test_mse"]) >= 0 for r in rows)
s = [float(r["seconds"]) for r in rows]
assert s == sorted(s) and s[0] >= 0
PY
if command -v gnuplot >/dev/null; then
  head -c 8 wf_plot.png | od -An -c | grep -q 'P   N   G' || fail "--plot wrote no PNG"
fi
# Bit stop: with a bit-fail limit of 10 every output passes at once.
run 0 "$ANNLOC" nn train xor.data -o bit.net --layers 2,4,1 --epochs 50 --stop-function bit \
  --bit-fail-limit 10 --desired-error 0
grep -qE '^epochs 1 .*desired error reached' out || fail "bit stop function: $(cat out)"
grep -q '^train_stop_function=1$' bit.net || fail "stop function not stored in the net"
grep -q '^bit_fail_limit=1.00000000000000000000e+01$' bit.net || fail "bit-fail limit not stored"
run 2 "$ANNLOC" nn train xor.data -o never.net --stop-function often
grep -q -- '--stop-function' err || fail "bad stop function: $(cat err)"
pass "training workflow"

# --- SOFTMAX classifier saved with the annloc extension line -------------------
{
  echo "8 2 2"
  for r in 1 2; do
    printf -- '-1 -1 \n1 0 \n-1 1 \n0 1 \n1 -1 \n0 1 \n1 1 \n1 0 \n'
  done
} > cls.data
run 0 "$ANNLOC" nn train cls.data -o cls.net --layers 2,6,2 \
  --hidden-activation SIGMOID_SYMMETRIC --output-activation SOFTMAX --epochs 200 --seed 5
tail -n1 cls.net | grep -qx 'annloc_output_activation=SOFTMAX' || fail "softmax extension line missing"
run 0 "$ANNLOC" nn info cls.net
grep -q 'SOFTMAX' out || fail "softmax net not read back as SOFTMAX: $(cat out)"
run 0 "$ANNLOC" nn run cls.net cls.data -o cls.out
python3 - cls.out <<'PY' || fail "softmax outputs do not sum to 1: $(cat cls.out)"
import sys
for l in open(sys.argv[1]):
    a, b = map(float, l.split())
    assert abs(a + b - 1) < 1e-5 and a >= 0 and b >= 0, l
PY
pass "softmax save/load"

# --- errors: exit 2, 'annloc: error:', no output file --------------------------
run 2 "$ANNLOC" nn train missing.data -o never.net
grep -q '^annloc: error:' err || fail "missing data: no 'annloc: error:' line: $(cat err)"
[ ! -e never.net ] && [ ! -e never.csv ] || fail "missing data: an output file was written"
run 2 "$ANNLOC" nn train xor.data --init missing.net -o never.net
grep -q '^annloc: error:' err || fail "missing --init net: $(cat err)"
[ ! -e never.net ] || fail "missing --init: an output file was written"
run 2 "$ANNLOC" nn test missing.net xor.data
grep -q '^annloc: error:' err || fail "test missing net: $(cat err)"
run 2 "$ANNLOC" nn run xor.net missing.data -o never.txt
grep -q '^annloc: error:' err || fail "run missing data: $(cat err)"
[ ! -e never.txt ] || fail "run missing data: output file was written"
run 2 "$ANNLOC" nn info missing.net
grep -q '^annloc: error:' err || fail "info missing net: $(cat err)"
printf '3 2 1\n1 2 3\n' > short.data
run 2 "$ANNLOC" nn train short.data -o never.net
grep -q '^annloc: error:.*short.data' err || fail "truncated data: $(cat err)"
[ ! -e never.net ] || fail "truncated data: an output file was written"
printf '1 3 1\n1 2 3\n1\n' > wide.data
run 2 "$ANNLOC" nn run xor.net wide.data -o never.txt
grep -q '^annloc: error:' err || fail "run with 3-input data on a 2-input net: $(cat err)"
[ ! -e never.txt ] || fail "width mismatch: output file was written"
pass "errors"

# Progress line on a terminal (only if util-linux 'script' is available).
if command -v script >/dev/null; then
  script -qefc "\"$ANNLOC\" nn train xor.data -o tty.net --layers 2,4,1 --epochs 2000 --seed 1" \
    /dev/null > tty.log 2>&1 || fail "train under a pseudo-terminal failed: $(cat tty.log)"
  grep -q '/2000' tty.log || fail "no progress line on a terminal: $(cat tty.log)"
  pass "progress on a terminal"
fi
echo "all nn CLI checks passed"
