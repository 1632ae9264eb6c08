#!/bin/sh
# Run each fuzz harness for a set time: sh tests/fuzz/run.sh BUILD SECONDS NAME...
# The corpus of NAME starts from tests/fuzz/seeds/NAME/, the files matched
# by the globs in tests/fuzz/NAME.seeds and tests/fuzz/regressions/NAME/,
# and grows in BUILD/corpus/NAME (never in the source tree). A crash is
# kept as BUILD/crashes/NAME-crash-...: copy it into
# tests/fuzz/regressions/NAME/ with the fix, so that make test replays it.
set -u
build=$1; secs=$2; shift 2
status=0
for name in "$@"; do
  bin="$build/fuzz/fuzz_$name"
  corpus="$build/corpus/$name"
  mkdir -p "$corpus" "$build/crashes"
  for f in tests/fuzz/seeds/"$name"/* tests/fuzz/regressions/"$name"/*; do
    [ -f "$f" ] && cp -f "$f" "$corpus/"
  done
  if [ -f "tests/fuzz/$name.seeds" ]; then
    while IFS= read -r glob; do
      for f in $glob; do [ -f "$f" ] && cp -f "$f" "$corpus/seed-$(basename "$f")"; done
    done < "tests/fuzz/$name.seeds"
  fi
  echo "fuzz $name: ${secs} s"
  # -timeout: one input taking longer than 10 s is a finding; -rss_limit_mb
  # likewise for memory. The log goes to a file: libFuzzer is verbose.
  log="$build/fuzz-$name.log"
  # FUZZ_SEED fixes libFuzzer's random seed (CI), so that a pass can be
  # repeated; unset or 0, libFuzzer picks one.
  "$bin" -seed="${FUZZ_SEED:-0}" -max_total_time="$secs" -timeout=10 -rss_limit_mb=2048 -max_len=65536 \
         -print_final_stats=1 -artifact_prefix="$build/crashes/$name-" \
         "$corpus" > "$log" 2>&1
  rc=$?
  runs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$log" | tail -1)
  if [ $rc -ne 0 ]; then
    echo "fuzz $name: FAILED after ${runs:-?} runs (exit $rc); see $log:"
    grep -E "ERROR|SUMMARY|fuzz: |Test unit written" "$log" | head -20
    status=1
  else
    echo "fuzz $name: ${runs:-?} runs, no failure"
  fi
done
exit $status
