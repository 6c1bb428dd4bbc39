#!/usr/bin/env bash
# Run one cmocka test program and record its counts for tests/summarize.sh.
#   run-suite.sh RESULTS_DIR NAME PROGRAM [ARGS...]
# Prints the program's own output; exits with its status.
set -u
dir=$1 name=$2; shift 2
mkdir -p "$dir"
log="$dir/$name.log"
"$@" 2>&1 | tee "$log"
rc=${PIPESTATUS[0]}
count() { sed -n "s/^\[  $1 *\] \([0-9]*\) test.*/\1/p" "$log" | awk '{s+=$1} END {print s+0}'; }
p=$(count PASSED); f=$(count FAILED); s=$(count SKIPPED)
# A crash or a non-zero exit with no FAILED line still counts as a failure.
if [ "$rc" -ne 0 ] && [ "$f" -eq 0 ]; then f=1; echo "$name: exited with status $rc"; fi
if [ "$p" -eq 0 ] && [ "$f" -eq 0 ] && [ "$s" -eq 0 ]; then f=1; echo "$name: ran no test"; fi
echo "$name $p $f $s" > "$dir/$name.result"
exit "$rc"
