#!/usr/bin/env bash
# The repository stands alone: no tracked file refers to a path outside it (a sibling folder
# such as the project's former shared docs, the tool library, or an absolute path of the
# machine it was written on). Usage: self_contained.sh SOURCE_DIR [FORBIDDEN_ABSOLUTE_DIR ...]
# Exit 0 when clean; 1 with a FILE:LINE: reason per hit.
set -euo pipefail
src=$(cd "$1" && pwd)
shift
cd "$src"
if git rev-parse --is-inside-work-tree >/dev/null 2>&1 && [ "$(git rev-parse --show-toplevel)" = "$src" ]; then
  mapfile -d '' files < <(git ls-files -z)
else
  mapfile -d '' files < <(find . -type f -not -path './.git/*' -not -path './build*' -print0)
fi
# Relative paths that leave the checkout for the folders beside it.
patterns=('\.\./+(shared|reference|\.library)(/|\b)')
# The checkout's own absolute path and the folder it sits in (where the machine keeps its
# projects), plus any given on the command line. A generic temporary folder is not the machine's
# own: a clone there may still show `/tmp/…` in an example.
for dir in "$src" "$(dirname "$src")" "$@"; do
  case "$dir" in /|/tmp|/var/tmp) continue ;; esac
  patterns+=("$(printf '%s' "$dir/" | sed 's/[][\.*^$+?(){}|]/\\&/g')")
done
status=0
for p in "${patterns[@]}"; do
  if [ "${#files[@]}" -gt 0 ] && hits=$(grep -nIE -- "$p" "${files[@]}" 2>/dev/null); then
    while IFS= read -r hit; do
      echo "${hit%%:*}:$(cut -d: -f2 <<<"$hit"): refers outside the repository"
    done <<<"$hits"
    status=1
  fi
done
exit "$status"
