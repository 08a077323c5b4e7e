#!/usr/bin/env bash
# Checks a commit message against DEVELOPERS.md's rule: a subject of at most
# 72 characters without a trailing period, then a blank line before any body.
# As a hook: ln -s ../../scripts/check-commit-msg.sh "$(git rev-parse --git-common-dir)/hooks/commit-msg"
# On a range: scripts/check-commit-msg.sh --range main..HEAD
set -euo pipefail

check() {  # $1: message text, $2: what it is (for the error)
  local subject second
  subject=$(printf '%s\n' "$1" | grep -v '^#' | sed -n 1p)
  second=$(printf '%s\n' "$1" | grep -v '^#' | sed -n 2p)
  local n=${#subject}
  if [ "$n" -eq 0 ]; then echo "commit-msg: $2: empty subject" >&2; return 1; fi
  if [ "$n" -gt 72 ]; then
    echo "commit-msg: $2: subject is $n characters (at most 72): $subject" >&2; return 1
  fi
  case "$subject" in *.) echo "commit-msg: $2: subject ends with a period" >&2; return 1 ;; esac
  if [ -n "$second" ]; then
    echo "commit-msg: $2: the subject must be followed by a blank line" >&2; return 1
  fi
}

if [ "${1:-}" = "--range" ]; then
  [ $# -eq 2 ] || { echo "usage: check-commit-msg.sh --range A..B | MSG_FILE" >&2; exit 2; }
  status=0
  for c in $(git rev-list "$2"); do
    check "$(git log -1 --format=%B "$c")" "$(git log -1 --format=%h "$c")" || status=1
  done
  exit $status
fi
[ $# -eq 1 ] || { echo "usage: check-commit-msg.sh --range A..B | MSG_FILE" >&2; exit 2; }
check "$(cat "$1")" "$1"
