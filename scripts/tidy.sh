#!/usr/bin/env bash
# clang-tidy over the project's translation units, with a result cache (like ccache, for lint).
#
#   bash scripts/tidy.sh BUILD_DIR        (BUILD_DIR/compile_commands.json; run from the repo)
#
# A unit that passed clang-tidy (exit 0, no "error:" or "warning:" line) leaves a stamp file
# ${FRFKIT_TIDY_CACHE:-$HOME/.cache/frfkit-tidy}/<key>; while the key is the same, the unit is not
# checked again ("cached: UNIT"). The key is a sha256 over everything that decides the result:
#   - `clang-tidy --version` and this script's clang-tidy arguments;
#   - every tracked .clang-tidy (path and content);
#   - the unit's compile command(s) from compile_commands.json, with the build dir and the repo
#     root replaced by placeholders, so that another clone at another path gets the same key;
#   - every file the unit includes (the compiler's -M with the unit's own flags): for files inside
#     the repo (or the build dir) the relative path and the content, comments included (NOLINT);
#     for system headers the path and the content, so a changed dependency changes the key.
# Failures are never stamped, so they are checked (and reported) on every run.
#
# Environment:
#   FRFKIT_TIDY_CACHE=DIR   the cache folder; FRFKIT_TIDY_CACHE=off checks every unit, no cache.
#   FRFKIT_TIDY_UNITS=REGEX only the units whose repo-relative path matches (grep -E), for testing.
#   FRFKIT_TIDY_JOBS=N      parallel clang-tidy runs (default: nproc).
set -euo pipefail

# --- one unit (run by xargs below): tidy.sh --one UNIT KEY ------------------------------------
if [ "${1:-}" = "--one" ]; then
  unit=$2 key=$3
  safe=${unit//\//__}
  log="$TIDY_WORK/$safe.log"
  start=$SECONDS
  rc=0
  clang-tidy -p "$TIDY_BUILD" --quiet --extra-arg=-Wno-unknown-warning-option "$unit" >"$log" 2>&1 || rc=$?
  took=$((SECONDS - start))
  if [ "$rc" -eq 0 ] && ! grep -Eq '(error|warning):' "$log"; then
    if [ "$key" != "-" ] && [ "$TIDY_CACHE" != "off" ]; then
      tmp=$(mktemp "$TIDY_CACHE/.stamp.XXXXXX")
      printf '%s\n' "$unit" >"$tmp"
      mv -f "$tmp" "$TIDY_CACHE/$key"
    fi
    echo "ok: $unit (${took} s)"
    echo checked >"$TIDY_WORK/$safe.status"
  else
    echo "FAILED: $unit (exit $rc, ${took} s)"
    echo failed >"$TIDY_WORK/$safe.status"
  fi
  exit 0
fi

# --- driver ------------------------------------------------------------------------------------
if [ $# -ne 1 ]; then
  echo "usage: bash scripts/tidy.sh BUILD_DIR" >&2
  exit 2
fi
t0=$SECONDS
build=$(cd "$1" && pwd -P)
root=$(git rev-parse --show-toplevel)
root=$(cd "$root" && pwd -P)
cd "$root"
db="$build/compile_commands.json"
if [ ! -f "$db" ]; then
  echo "tidy: $db is missing (configure with CMAKE_EXPORT_COMPILE_COMMANDS=ON)" >&2
  exit 2
fi
cache=${FRFKIT_TIDY_CACHE:-$HOME/.cache/frfkit-tidy}
[ "$cache" = "off" ] || mkdir -p "$cache"
jobs=${FRFKIT_TIDY_JOBS:-$(nproc)}

# The same units as always: git's pathspec '*' also matches '/', so sub-folders are included.
mapfile -t units < <(git ls-files 'libfrf/src/*.cpp' 'libmatch/src/*.cpp' 'apps/*.cpp')
if [ -n "${FRFKIT_TIDY_UNITS:-}" ]; then
  mapfile -t units < <(printf '%s\n' "${units[@]}" | grep -E -- "$FRFKIT_TIDY_UNITS" || true)
fi
if [ "${#units[@]}" -eq 0 ]; then
  echo "tidy: no units" >&2
  exit 2
fi

work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT

# Keys: "KEY UNIT" per line, KEY "-" where none could be made (then the unit is always checked).
if [ "$cache" = "off" ]; then
  for u in "${units[@]}"; do printf -- '- %s\n' "$u"; done >"$work/keys"
else
  printf '%s\n' "${units[@]}" >"$work/units"
  python3 - "$root" "$build" "$db" "$jobs" "$work/units" >"$work/keys" <<'PY'
import concurrent.futures, hashlib, json, os, shlex, subprocess, sys

root, build, db, jobs = sys.argv[1], sys.argv[2], sys.argv[3], int(sys.argv[4])
units = [line.strip() for line in open(sys.argv[5]) if line.strip()]

def abspath(p, base):
    return os.path.realpath(os.path.join(base, p))

def inside(p, top):
    return p == top or p.startswith(top + os.sep)

def placeholders(s):
    # The build dir first: it may lie inside the repo.
    return s.replace(build, "@BUILD@").replace(root, "@ROOT@")

entries = {}
for e in json.load(open(db)):
    f = abspath(e["file"], e["directory"])
    entries.setdefault(f, []).append(e)

def args_of(e):
    return e["arguments"] if "arguments" in e else shlex.split(e["command"])

def deps_args(args):
    """The compile command turned into `-M` (deps on stdout): no output file, no -MD & co."""
    out, skip = [], False
    for a in args:
        if skip:
            skip = False
            continue
        if a in ("-o", "-MF", "-MT", "-MQ"):
            skip = True
            continue
        if a in ("-c", "-MD", "-MMD", "-M", "-MM", "-MP", "-MG") or a.startswith(("-o", "-MF", "-MT", "-MQ")):
            continue
        out.append(a)
    return out + ["-M"]

def parse_deps(text):
    text = text.replace("\\\n", " ")
    _, _, rest = text.partition(": ")
    deps, cur, i = [], "", 0
    while i < len(rest):
        c = rest[i]
        if c == "\\" and i + 1 < len(rest) and rest[i + 1] == " ":
            cur += " "
            i += 2
            continue
        if c.isspace():
            if cur:
                deps.append(cur)
            cur = ""
        else:
            cur += c
        i += 1
    if cur:
        deps.append(cur)
    return deps

content_cache = {}
def file_digest(p):
    d = content_cache.get(p)
    if d is None:
        with open(p, "rb") as fh:
            d = hashlib.sha256(fh.read()).hexdigest()
        content_cache[p] = d
    return d

def common():
    h = hashlib.sha256()
    h.update(b"frfkit-tidy v1\0clang-tidy -p BUILD --quiet --extra-arg=-Wno-unknown-warning-option\0")
    h.update(subprocess.run(["clang-tidy", "--version"], capture_output=True, check=True).stdout)
    cfgs = subprocess.run(["git", "ls-files", "-z", "--", ".clang-tidy", "*/.clang-tidy"],
                          capture_output=True, check=True, cwd=root).stdout.split(b"\0")
    for c in sorted(x for x in cfgs if x):
        h.update(b"config\0" + c + b"\0")
        with open(os.path.join(root, c.decode()), "rb") as fh:
            h.update(fh.read() + b"\0")
    return h.hexdigest()

base = common()

def key(unit):
    f = abspath(unit, root)
    es = entries.get(f)
    if not es:
        print(f"tidy: {unit} is not in {db}", file=sys.stderr)
        return "-"
    h = hashlib.sha256()
    h.update(base.encode() + b"\0")
    deps = set()
    for e in es:
        h.update(b"command\0" + placeholders(e["directory"]).encode() + b"\0")
        args = args_of(e)
        h.update(placeholders(shlex.join(args)).encode() + b"\0")
        r = subprocess.run(deps_args(args), cwd=e["directory"], capture_output=True, text=True)
        if r.returncode != 0:
            print(f"tidy: no dependency list for {unit} (no cache for it):\n{r.stderr}", file=sys.stderr)
            return "-"
        deps.update(abspath(d, e["directory"]) for d in parse_deps(r.stdout))
    for d in sorted(deps, key=placeholders):
        kind = b"repo" if inside(d, build) or inside(d, root) else b"system"
        h.update(kind + b"\0" + placeholders(d).encode() + b"\0" + file_digest(d).encode() + b"\0")
    return h.hexdigest()

with concurrent.futures.ThreadPoolExecutor(max_workers=jobs) as pool:
    for unit, k in zip(units, pool.map(key, units)):
        print(k, unit)
PY
fi

# Cached units are reported and dropped; the rest go to clang-tidy, in parallel.
todo=()
ncached=0
while read -r key unit; do
  if [ "$key" != "-" ] && [ -e "$cache/$key" ]; then
    echo "cached: $unit"
    ncached=$((ncached + 1))
  else
    todo+=("$key" "$unit")
  fi
done <"$work/keys"

if [ "${#todo[@]}" -gt 0 ]; then
  # Pairs "UNIT KEY" for `--one`.
  for ((i = 0; i < ${#todo[@]}; i += 2)); do printf '%s\n%s\n' "${todo[i + 1]}" "${todo[i]}"; done |
    TIDY_WORK="$work" TIDY_BUILD="$build" TIDY_CACHE="$cache" \
      xargs -d '\n' -P "$jobs" -n 2 bash "$root/scripts/tidy.sh" --one || true
fi

nchecked=0
nfailed=0
for ((i = 0; i < ${#todo[@]}; i += 2)); do
  unit=${todo[i + 1]}
  safe=${unit//\//__}
  status=$(cat "$work/$safe.status" 2>/dev/null || echo failed)
  nchecked=$((nchecked + 1))
  if [ "$status" != "checked" ]; then
    nfailed=$((nfailed + 1))
    echo "== clang-tidy $unit"
    cat "$work/$safe.log" 2>/dev/null || echo "(no output: the run did not finish)"
  fi
done

cache_note="cache $cache"
[ "$cache" = "off" ] && cache_note="cache off"
echo "tidy: ${#units[@]} units: $nchecked checked, $ncached cached, $nfailed failed," \
  "$((SECONDS - t0)) s ($cache_note)"
[ "$nfailed" -eq 0 ]
