#!/usr/bin/env bash
# Sum up the result files the test targets wrote (one "<name> <passed> <failed> <skipped>"
# line per suite) and print the closing line; exit non-zero on any failure.
set -u
dir=${1:?usage: summarize.sh RESULTS_DIR}
passed=0 failed=0 skipped=0
shopt -s nullglob
for f in "$dir"/*.result; do
    while read -r name p f_ s; do
        passed=$((passed + p)); failed=$((failed + f_)); skipped=$((skipped + s))
        [ "$f_" -gt 0 ] && echo "FAILED suite: $name ($f_ failed)"
        [ "$s" -gt 0 ] && echo "SKIPPED in suite: $name ($s skipped)"
    done < "$f"
done
echo "check: $passed passed, $failed failed, $skipped skipped"
[ "$failed" -eq 0 ]
