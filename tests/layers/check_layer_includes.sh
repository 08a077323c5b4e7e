#!/usr/bin/env bash
# Fails when a source file under <root>/src/annloc/<layer>/ includes
# "annloc/<other>/..." for a layer <other> that <layer> may not use, or when
# a benchmark under <root>/bench includes the experiments.
#
# The layers and their direct dependencies (the graph in DEVELOPERS.md,
# "Layers"); a layer may use everything its dependencies may use. Tests
# (*_test.cc, *_test_helpers.h, *_test_util.h) may also use io, to read
# fixtures and round-trip files.
#
#   usage: check_layer_includes.sh <root>
set -euo pipefail

declare -A DEPS=(
  [common]=""
  [geometry]="common"
  [world]="geometry"
  [sensor]="world"
  [sim]="sensor"
  [localization]="sim"
  [planning]="world"
  [nn]="common"
  [learned]="nn localization planning"
  [io]="learned"
  [experiments]="io"
)
TEST_EXTRA="io"

root=${1:?usage: check_layer_includes.sh <root>}

# The layers 'layer' may include: itself and the closure of its dependencies.
closure() {
  local todo=("$1") seen=" " l d
  while ((${#todo[@]})); do
    l=${todo[0]}
    todo=("${todo[@]:1}")
    [[ $seen == *" $l "* ]] && continue
    seen+="$l "
    for d in ${DEPS[$l]}; do todo+=("$d"); done
  done
  echo "$seen"
}

status=0
for dir in "$root"/src/annloc/*/; do
  layer=$(basename "$dir")
  if [[ -z ${DEPS[$layer]+set} ]]; then
    echo "$dir: layer '$layer' is not in the layer graph" >&2
    status=1
    continue
  fi
  allowed=$(closure "$layer")
  test_allowed=$allowed
  for extra in $TEST_EXTRA; do test_allowed+="$(closure "$extra")"; done
  while IFS=: read -r file line text; do
    [[ $text =~ \"annloc/([a-z_]+)/ ]] || continue
    used=${BASH_REMATCH[1]}
    [[ -z ${DEPS[$used]+set} ]] && continue  # generated headers (source_dir.h)
    ok=$allowed
    case ${file##*/} in
      *_test.cc | *_test_helpers.h | *_test_util.h) ok=$test_allowed ;;
    esac
    if [[ $ok != *" $used "* ]]; then
      echo "$file:$line: layer '$layer' may not include annloc/$used/ ($text)" >&2
      status=1
    fi
  done < <(grep -rnE '^#include "annloc/[a-z_]+/' "$dir" --include='*.h' --include='*.cc' || true)
done
if [[ -d $root/bench ]]; then
  if grep -rnE '^#include "annloc/experiments/' "$root/bench" >&2; then
    echo "$root/bench: benchmarks time the library layers, not the experiments" >&2
    status=1
  fi
fi
exit $status
