#!/usr/bin/env bash
# self_contained.sh must find what it looks for: a tree with one reference to a sibling
# folder and one absolute path of its own location fails with both named; without them it passes.
set -euo pipefail
checker="$(dirname "$0")/self_contained.sh"
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
mkdir -p "$tmp/repo/docs"
printf 'see docs/MATH.md §8\n' >"$tmp/repo/docs/ok.md"
bash "$checker" "$tmp/repo" || { echo "FAIL: a clean tree was refused"; exit 1; }
printf 'line one\nthe maths: ..%sshared/docs/MATH.md\n' / >"$tmp/repo/a.cpp"
printf 'data in %s/repo/datasets\n' "$tmp" >"$tmp/repo/b.txt"
if out=$(bash "$checker" "$tmp/repo"); then
  echo "FAIL: references outside the tree were not found"; exit 1
fi
grep -qx './a.cpp:2: refers outside the repository' <<<"$out" || { echo "FAIL: a.cpp:2 missing in: $out"; exit 1; }
grep -qx './b.txt:1: refers outside the repository' <<<"$out" || { echo "FAIL: b.txt:1 missing in: $out"; exit 1; }
echo "ok"
