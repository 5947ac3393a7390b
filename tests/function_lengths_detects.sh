#!/usr/bin/env bash
# scripts/function_lengths.py fails on a function one line over the limit and passes one at it,
# a lambda counting toward its function and a struct or namespace not being one.
set -euo pipefail
script="$1"
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
body() {  # a function of $1 lines in all, its last 10 body lines inside a lambda
  echo "namespace a {"
  echo "struct S {"
  echo "  int f(int x) const {"
  for ((i = 0; i < $1 - 13; ++i)); do echo "    x += $i;"; done
  echo "    auto g = [&](int y) {"
  for ((i = 0; i < 8; ++i)); do echo "      y += $i;"; done
  echo "      return y; };"
  echo "    return g(x);"
  echo "  }"
  echo "};"
  echo "}  // namespace a"
}
body 81 > "$tmp/long.cpp"
body 80 > "$tmp/ok.cpp"
if python3 "$script" --max 80 "$tmp/long.cpp" > "$tmp/out" 2>&1; then
  echo "an 81-line function passed"; cat "$tmp/out"; exit 1
fi
grep -q "^   81  $tmp/long.cpp:3  f$" "$tmp/out" || { echo "not reported as 81 lines:"; cat "$tmp/out"; exit 1; }
python3 "$script" --max 80 "$tmp/ok.cpp" > "$tmp/out" 2>&1 || { echo "an 80-line function failed"; cat "$tmp/out"; exit 1; }
echo "ok"
