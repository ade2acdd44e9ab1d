#!/bin/sh
# SPDX-License-Identifier: MIT
# Runs the fuzzers of BUILD_FUZZ for SECONDS each (make fuzz): corpora in BUILD_FUZZ/corpus/<fuzzer>/ (kept
# between runs, seeded with the bundled cases and fuzz/seeds/), findings in BUILD_FUZZ/findings/. Prints each
# fuzzer's executions and findings; exits 1 when any fuzzer found something.
set -u
build=$1
seconds=$2
found=0
mkdir -p "$build/findings"
for fuzzer in fuzz_case fuzz_initial_csv fuzz_frames; do
  corpus="$build/corpus/$fuzzer"
  mkdir -p "$corpus"
  case $fuzzer in
    fuzz_case)
      i=0; for f in $(find cases -name '*.toml'); do i=$((i + 1)); cp "$f" "$corpus/seed_$i.toml"; done ;;
    fuzz_initial_csv) cp fuzz/seeds/csv/* "$corpus/" ;;
    fuzz_frames) cp fuzz/seeds/frames/* "$corpus/" ;;
  esac
  log="$build/findings/$fuzzer.log"
  "$build/fuzz/$fuzzer" -max_total_time="$seconds" -timeout=10 -rss_limit_mb=2048 \
    -artifact_prefix="$build/findings/$fuzzer-" "$corpus" >"$log" 2>&1
  status=$?
  runs=$(grep -o 'Done [0-9]* runs' "$log" | tail -1 | grep -o '[0-9][0-9]*')
  [ -z "$runs" ] && runs=$(grep -o '^#[0-9]*' "$log" | tail -1 | tr -d '#')
  artifacts=$(ls "$build/findings" | grep -c "^$fuzzer-" || true)
  echo "$fuzzer: $runs executions in ${seconds} s, exit $status, $artifacts finding(s) (log: $log)"
  [ "$status" -ne 0 ] || [ "$artifacts" -ne 0 ] && found=1
done
exit $found
