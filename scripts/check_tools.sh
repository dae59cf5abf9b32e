#!/usr/bin/env bash
# Checks that every external command the tests ran comes from a package that scripts/setup.sh
# installs, so that CI passes on a fresh machine, not only on one where a tool was installed by
# hand (ccache was one).
#
# usage: scripts/check_tools.sh STRACE_LOG [ALLOWED_DIR]...
#   STRACE_LOG   the output of `strace -f -qq -e trace=execve -o LOG ctest ...`: every program
#                the tests started, successfully (a failed execve, such as a PATH search miss,
#                is not a use)
#   ALLOWED_DIR  directories whose programs are the project's own (the source and build trees,
#                the temporary directory); default: the source tree and /tmp
#
# A program is accepted when the Debian package that owns it (dpkg -S) is
#   - in setup.sh's list (setup.sh --list-packages), or
#   - a dependency of one of them (Depends and Pre-Depends, recursively), or
#   - of priority required or important: on every Debian system.
# A program that no package owns (/usr/local/bin, a pyenv python, a tool copied by hand) fails.
# Prints each command with its package; exit 1 naming what is not installed by setup.sh.
set -euo pipefail
src=$(cd "$(dirname "$0")/.." && pwd)
log=${1:?usage: check_tools.sh STRACE_LOG [ALLOWED_DIR]...}
shift
allowed_dirs=("$src" /tmp "${TMPDIR:-/tmp}" "$@")
[ -s "$log" ] || { echo "check_tools: $log: empty or missing: no commands recorded" >&2; exit 1; }

# the programs started: execve("PATH", ...) = 0 (strace -f prints "PID execve(...")
mapfile -t progs < <(grep -E 'execve\("[^"]+",.*\) = 0$' "$log" | sed -E 's/^[0-9]+ +//; s/^execve\("([^"]+)".*/\1/' | sort -u)
[ ${#progs[@]} -gt 0 ] || { echo "check_tools: $log: no successful execve lines" >&2; exit 1; }

# the packages setup.sh installs, with their dependencies, and the base system
mapfile -t listed < <(bash "$src/scripts/setup.sh" --list-packages)
declare -A ok_pkg=()
for p in "${listed[@]}"; do ok_pkg[$p]=setup.sh; done
# (with --recurse, every package reached is printed once at the start of a line)
while read -r p; do
  [ -z "${ok_pkg[$p]:-}" ] && ok_pkg[$p]="dependency"
done < <(apt-cache depends --recurse --installed --no-recommends --no-suggests --no-conflicts \
           --no-breaks --no-replaces --no-enhances "${listed[@]}" 2>/dev/null |
         grep -E '^[a-z0-9]' | sed 's/:.*//' | sort -u)
while read -r p prio; do
  case $prio in required|important) [ -z "${ok_pkg[$p]:-}" ] && ok_pkg[$p]="priority $prio" ;; esac
done < <(dpkg-query -W -f='${Package} ${Priority}\n')

owner() {  # PATH -> the package that owns it, or nothing
  local f=$1 alt
  local out
  for alt in "$f" "$(readlink -f "$f")" "${f#/usr}" "/usr$f" "$(readlink -f "$f" | sed 's#^/usr##')"; do
    [ -n "$alt" ] || continue
    out=$(dpkg -S "$alt" 2>/dev/null | grep -v '^diversion' | head -1 | cut -d: -f1 | cut -d, -f1) || true
    [ -n "$out" ] && { echo "$out"; return 0; }
  done
  return 0
}

bad=0
for prog in "${progs[@]}"; do
  own=0
  for d in "${allowed_dirs[@]}"; do
    case $prog in "$d"/*) own=1 ;; esac
  done
  if [ $own = 1 ]; then continue; fi
  pkg=$(owner "$prog")
  if [ -z "$pkg" ]; then
    echo "NOT INSTALLED BY setup.sh: $prog: no Debian package owns it"
    bad=1
  elif [ -z "${ok_pkg[$pkg]:-}" ]; then
    echo "NOT INSTALLED BY setup.sh: $prog: package $pkg is not in setup.sh's list nor a dependency of it"
    bad=1
  else
    echo "ok $prog ($pkg: ${ok_pkg[$pkg]})"
  fi
done
if [ $bad = 1 ]; then
  echo "check_tools: the tests ran commands that a fresh machine set up by scripts/setup.sh lacks" >&2
  exit 1
fi
echo "check_tools: all ${#progs[@]} commands the tests ran come from setup.sh's packages or the base system"
