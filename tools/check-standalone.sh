#!/usr/bin/env bash
# Shows that the repository stands alone: clones a commit (default HEAD) into a fresh temporary
# directory with nothing beside it, and runs the README's test command, `bash tools/test.sh`,
# there. A build step, test or script that reaches outside the repository (a sibling directory, a
# file of this machine) fails in that clone.
#
# Usage: bash tools/check-standalone.sh [--keep] [COMMIT]
#   --keep   leave the temporary clone (and its build trees) in place for inspection
#   COMMIT   what to clone (default HEAD); uncommitted changes are not part of the check
#
# It takes as long as a CI run (a full build, every test, and beside them the sanitizer tests, the
# fuzzers' CI form and clang-tidy: under 20 minutes on 2 cores, BENCHMARKS.md "CI") and needs what
# tools/test.sh needs. CI does not run it: CI itself already runs on a clean clone. The quick static half
# of the check, that no tracked file refers outside the repository, runs in every ctest run
# (tests/repo/check_no_outside_refs.sh, ctest repo.standalone).
set -euo pipefail
keep=0
if [[ ${1:-} == --keep ]]; then keep=1; shift; fi
source_repo=$(cd "$(dirname "$0")/.." && pwd)
commit=$(git -C "$source_repo" rev-parse --verify "${1:-HEAD}^{commit}")
if [[ -n $(git -C "$source_repo" status --porcelain) ]]; then
  echo "check-standalone: note: the work tree has uncommitted changes; checking commit $commit only" >&2
fi

scratch=$(mktemp -d "${TMPDIR:-/tmp}/dualpose-standalone.XXXXXX")
cleanup() {
  if ((keep)); then echo "check-standalone: clone kept in $scratch/dualpose" >&2; else rm -rf "$scratch"; fi
}
trap cleanup EXIT

clone="$scratch/dualpose"  # the only entry of $scratch: nothing beside the clone
git clone --quiet --no-checkout "$source_repo" "$clone"
git -C "$clone" checkout --quiet --detach "$commit"
git -C "$clone" remote remove origin  # no way back to the source tree
echo "check-standalone: $commit in $clone (alone in $scratch)" >&2

start=$SECONDS
if (cd "$clone" && bash tools/test.sh); then
  echo "check-standalone: PASS: a clone of $commit with nothing beside it passes tools/test.sh ($((SECONDS - start)) s)"
else
  status=$?
  echo "check-standalone: FAIL (status $status) after $((SECONDS - start)) s; rerun with --keep to inspect" >&2
  exit "$status"
fi
