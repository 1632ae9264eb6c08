#!/bin/sh
# Run the benchmark programs; each prints "bench NAME median VALUE UNIT (n=N)".
set -u
echo "machine: $(uname -srm); $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | sed 's/^ //'); $(nproc) cores"
rc=0
for b in "$@"; do "$b" || rc=1; done
exit $rc
