#!/bin/sh
# install_test.sh — make install into a staging directory, then: every file
# in place, the example built against it with pkg-config (shared and
# static) and run, the installed program run from another directory with
# its own data, the man page rendered without warnings, and make uninstall
# leaving nothing. Run by `make test` (CP_BUILD: the build directory).
set -eu
top=$(cd "$(dirname "$0")/.." && pwd)
make=${MAKE:-make}
stage=$(mktemp -d /tmp/cp_install_XXXXXX)
work=$(mktemp -d /tmp/cp_install_work_XXXXXX)
trap 'rm -rf "$stage" "$work"' EXIT INT TERM
pass=0
fail=0
check() { # check WHAT COMMAND...
    what=$1
    shift
    if "$@" >"$work/out" 2>&1; then
        pass=$((pass + 1))
    else
        fail=$((fail + 1))
        echo "install test FAILED: $what"
        sed 's/^/  /' "$work/out" | head -20
    fi
}

prefix=${CP_PREFIX:-/usr/local}
build=${CP_BUILD_DIR:-build}
"$make" -s -C "$top" install DESTDIR="$stage" PREFIX="$prefix" BUILD="$build" >"$work/install.log" 2>&1 || {
    cat "$work/install.log"
    echo "0 passed, 1 failed"
    exit 1
}
u=$stage$prefix
for f in bin/crashpulse lib/libcrashpulse.a lib/libcrashpulse.so.0 lib/libcrashpulse.so \
         lib/pkgconfig/crashpulse.pc include/crashpulse.h include/crashpulse/model.h \
         include/crashpulse/version.h share/crashpulse/fonts/DejaVuSans.ttf \
         share/crashpulse/fonts/LICENSE share/crashpulse/templates/report-full.tmpl \
         share/crashpulse/templates/brach2003.ini share/man/man1/crashpulse.1; do
    check "installed $f" test -e "$u/$f"
done
check "soname" sh -c "objdump -p '$u/lib/libcrashpulse.so' | grep -q 'SONAME *libcrashpulse.so.0'"
check "only cp_ names exported" sh -c \
    "! nm -D --defined-only '$u/lib/libcrashpulse.so' | awk '{print \$3}' | grep -v '^cp_' | grep -q ."

pc() { PKG_CONFIG_PATH="$u/lib/pkgconfig" PKG_CONFIG_SYSROOT_DIR="$stage" pkg-config "$@" crashpulse; }
cflags=$(pc --cflags)
cc=${CC:-cc}
check "example builds against the shared library" \
    sh -c "$cc -std=c11 -Wall -Wextra -Werror '$top/examples/simulate_case.c' $cflags $(pc --libs) -o '$work/ex_shared'"
check "example runs with the shared library" \
    sh -c "LD_LIBRARY_PATH='$u/lib' '$work/ex_shared' '$u/share/crashpulse' '$work/shared.png' | grep -q 'dt = 0.4'"
check "shared example links libcrashpulse.so.0" \
    sh -c "LD_LIBRARY_PATH='$u/lib' ldd '$work/ex_shared' | grep -q 'libcrashpulse.so.0 => $u/lib'"
static_libs=$(pc --static --libs | sed 's/-lcrashpulse/-l:libcrashpulse.a/')
check "example builds statically" \
    sh -c "$cc -std=c11 -Wall -Wextra -Werror '$top/examples/simulate_case.c' $cflags $static_libs -o '$work/ex_static'"
check "static example needs no libcrashpulse.so" sh -c "! ldd '$work/ex_static' | grep -q libcrashpulse"
check "example runs statically linked" \
    sh -c "'$work/ex_static' '$u/share/crashpulse' '$work/static.png' | grep -q 'dt = 0.4'"
check "example PNG written" test -s "$work/static.png"

# the installed program, from elsewhere, with no option: its own data
check "installed program writes a report" \
    sh -c "cd '$work' && env -u CRASHPULSE_DATA_DIR '$u/bin/crashpulse' report -o r.pdf"
check "the installed program finds its own data directory" \
    sh -c "cd '$work' && env -u CRASHPULSE_DATA_DIR '$u/bin/crashpulse' --version | grep -qx 'data directory: $u/share/crashpulse'"
check "the report names the template by its place in the data directory" \
    sh -c "pdftotext '$work/r.pdf' - | grep -q 'templates/report-full.tmpl (crashpulse data directory)'"
check "--data-dir is honoured" \
    sh -c "cd '$work' && '$u/bin/crashpulse' --data-dir '$u/share/crashpulse' report -o r2.pdf"
check "man page renders without warnings" \
    sh -c "MANWIDTH=80 man --warnings -l '$u/share/man/man1/crashpulse.1' 2>&1 >/dev/null | (! grep -q .)"

"$make" -s -C "$top" uninstall DESTDIR="$stage" PREFIX="$prefix" BUILD="$build" >"$work/uninstall.log" 2>&1 || true
check "uninstall removes every file" sh -c "test -z \"\$(find '$stage' -type f -o -type l)\""
echo "install: $pass passed, $fail failed"
[ "$fail" -eq 0 ]
