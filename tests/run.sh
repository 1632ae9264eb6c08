#!/bin/sh
# Run every test program given; print each one's cmocka output and close with
# one line CI can read: "N passed, N failed" (", N skipped" when cmocka
# skipped any).
set -u
passed=0; failed=0; skipped=0; failed_progs=""
CP_TEST_DIR=${CP_TEST_DIR:-$(pwd)/tests}; export CP_TEST_DIR
for t in "$@"; do
  # CP_TEST_WRAP: a tool to run each program under (make test-valgrind)
  out=$(${CP_TEST_WRAP:-} "$t" 2>&1); rc=$?
  printf '%s\n' "$out"
  p=$(printf '%s\n' "$out" | sed -n 's/^\[  PASSED  \] \([0-9]*\) test.*/\1/p' | tail -1)
  f=$(printf '%s\n' "$out" | sed -n 's/^\[  FAILED  \] \([0-9]*\) test.*/\1/p' | tail -1)
  k=$(printf '%s\n' "$out" | sed -n 's/^\[  SKIPPED \] \([0-9]*\) test.*/\1/p' | tail -1)
  passed=$((passed + ${p:-0}))
  skipped=$((skipped + ${k:-0}))
  if [ $rc -ne 0 ] && [ -z "$f" ]; then f=1; fi
  if [ -n "$f" ] && [ "$f" -gt 0 ]; then failed=$((failed + f)); failed_progs="$failed_progs $(basename "$t")"; fi
done
[ -n "$failed_progs" ] && echo "failing programs:$failed_progs"
if [ "$skipped" -gt 0 ]; then
  echo "$passed passed, $failed failed, $skipped skipped"
else
  echo "$passed passed, $failed failed"
fi
[ "$failed" -eq 0 ]
