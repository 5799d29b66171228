#!/bin/sh
# ./run.sh shows the compiler's errors: in a copy of the source tree with a syntax error put
# into a library file, ./run.sh (the README's main command) must exit non-zero, print the
# compiler's "file:line: error" for that line, say that the build failed, and run nothing.
# The copy's scripts/install-deps.sh is replaced by a no-op (installing packages is not this
# test's business; the real one has run before any test does).
# usage: run_sh_errors.sh SOURCE_ROOT
# Exit 77 (skipped) only when a tool the build needs (meson, ninja, a C compiler) is absent.
set -u
SRC=${1:?usage: run_sh_errors.sh SOURCE_ROOT}
say() { echo "run_sh_errors: $*" >&2; }
for t in meson ninja cc; do
    command -v "$t" >/dev/null 2>&1 || { say "no $t: skipped"; exit 77; }
done

W=$(mktemp -d) || exit 1
trap 'rm -rf "$W"' EXIT
mkdir "$W/src" || exit 1
# the tree without .git and without build directories (any directory meson set up)
for e in "$SRC"/* "$SRC"/.[!.]*; do
    [ -e "$e" ] || continue
    case ${e##*/} in .git) continue ;; esac
    [ -d "$e/meson-private" ] && continue
    cp -R "$e" "$W/src/" || { say "copy of $e failed"; exit 1; }
done
[ -x "$W/src/run.sh" ] || { say "no executable run.sh in $SRC"; exit 1; }
printf '#!/bin/sh\nexit 0\n' >"$W/src/scripts/install-deps.sh"

# the syntax error: a new last line of lib/status.c
f=$W/src/lib/status.c
[ -f "$f" ] || { say "lib/status.c missing"; exit 1; }
line=$(($(wc -l <"$f") + 1))
echo 'int at_run_sh_probe = ;' >>"$f"

"$W/src/run.sh" >"$W/out" 2>"$W/err"
rc=$?
fails=0
bad() { say "FAIL: $*"; fails=$((fails + 1)); }
[ "$rc" -ne 0 ] || bad "run.sh exited 0 on a broken build"
# gcc and clang both print "<path>/lib/status.c:LINE:COL: error: ..."
grep -E "lib/status\.c:$line:[0-9]+: error" "$W/err" >/dev/null ||
    bad "the compiler's error for lib/status.c:$line is not on run.sh's stderr"
grep -F "the build failed" "$W/err" >/dev/null || bad "no 'the build failed' line"
[ ! -s "$W/out" ] || bad "run.sh wrote to stdout (armtrack-dump ran?)"
if [ "$fails" -ne 0 ]; then
    say "run.sh exit status $rc; its stderr:"
    sed 's/^/  | /' "$W/err" >&2
    exit 1
fi
say "exit status $rc, the error line and the cause shown: ok"
exit 0
