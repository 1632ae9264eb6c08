#!/bin/sh
# layers_test.sh — each layer archive uses crashpulse names only from the
# layers below it: base from none, engine from base, io from engine and
# base, plot from base alone (not the engine: its errors and files come from
# base), figures (the standard figures built from results, the paper's
# figures, the Monte Carlo figures) from plot, io, engine and base, report
# from all. Run by `make test` (CP_BUILD: the build directory).
set -u
b=${CP_BUILD:?}
pass=0
fail=0
defined() { for l in "$@"; do nm --defined-only "$b/libcp_$l.a" 2>/dev/null | awk 'NF == 3 && $2 ~ /[TDRBC]/ {print $3}'; done | sort -u; }
check() { # check LAYER ALLOWED...
    layer=$1
    shift
    need=$(nm -u "$b/libcp_$layer.a" | awk '{print $2}' | grep '^cp_' | sort -u)
    have=$(defined "$layer" "$@")
    missing=$(printf '%s\n' "$need" | grep . | while read -r s; do
        printf '%s\n' "$have" | grep -qx "$s" || echo "$s"
    done)
    if [ -z "$missing" ]; then
        pass=$((pass + 1))
    else
        fail=$((fail + 1))
        echo "layers: $layer uses names from a layer it may not: $(echo $missing)"
    fi
}
check base
check engine base
check io engine base
check plot base
check figures plot io engine base
check report figures plot io engine base
echo "layers: $pass passed, $fail failed"
[ "$fail" -eq 0 ]
