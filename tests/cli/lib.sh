# Shared helpers for the CLI tests. Source it after setting ANNLOC and SCRATCH.
set -u
FAILS=0
PASSES=0
pass() { PASSES=$((PASSES + 1)); }
fail() { echo "FAIL: $*" >&2; FAILS=$((FAILS + 1)); }

# expect_ok CMD...: exit status 0.
expect_ok() {
  if "$@" >"$SCRATCH/out.txt" 2>"$SCRATCH/err.txt"; then pass; else
    fail "expected success: $* (exit $?): $(head -c 400 "$SCRATCH/err.txt")"; fi
}

# expect_bad_input OUTPUT_FILE PATTERN CMD...: exit 2, one "annloc: error:"
# line matching PATTERN on stderr, and OUTPUT_FILE not created.
expect_bad_input() {
  local out=$1 pattern=$2; shift 2
  rm -f "$out"
  "$@" >"$SCRATCH/out.txt" 2>"$SCRATCH/err.txt"
  local rc=$?
  if [ $rc -ne 2 ]; then fail "expected exit 2, got $rc: $*"; return; fi
  if ! grep -q "^annloc: error: .*$pattern" "$SCRATCH/err.txt"; then
    fail "error message for '$*' does not match '$pattern': $(cat "$SCRATCH/err.txt")"; return
  fi
  if [ "$(wc -l <"$SCRATCH/err.txt")" -ne 1 ]; then
    fail "error for '$*' is not one line: $(cat "$SCRATCH/err.txt")"; return
  fi
  if [ -n "$out" ] && [ -e "$out" ]; then fail "partial output $out left by: $*"; return; fi
  pass
}

finish() {
  echo "$PASSES passed, $FAILS failed"
  [ "$FAILS" -eq 0 ]
}
