#!/usr/bin/env bash
# The vdb plugin's exported symbols and dcbake's command-line contract:
# clear errors, non-zero exits, and never a partial or clobbered output.
#   test_vdb_tools.sh RESULTS_DIR VDB.so DCBAKE SCRATCH_DIR
set -u
results=$1 plugin=$2 dcbake=$3 scratch=$4
rm -rf "$scratch"; mkdir -p "$scratch" "$results"
suite=${SUITE:-vdb_tools}
passed=0 failed=0
ok()  { passed=$((passed + 1)); echo "[       OK ] $1"; }
bad() { failed=$((failed + 1)); echo "[  FAILED  ] $1"; }

# 1. Only the entry point is exported.
exports=$(nm -D --defined-only "$plugin" | awk '{print $3}' | sort | tr '\n' ' ')
if [ "$exports" = "dc_plugin_entry " ]; then ok "exports: only dc_plugin_entry"
else bad "exports: $plugin exports: $exports"; fi

# expect_fail NAME EXIT_CODE WORDS -- ARGS: dcbake must exit with the code
# and print every word on stderr.
expect_fail() {
    local name=$1 code=$2 words=$3; shift 4
    local err rc
    err=$("$dcbake" "$@" 2>&1 >/dev/null); rc=$?
    if [ "$rc" -ne "$code" ]; then bad "$name: exit $rc, expected $code ($err)"; return; fi
    local w
    IFS='|' read -ra list <<< "$words"
    for w in "${list[@]}"; do
        case "$err" in *"$w"*) ;; *) bad "$name: message lacks '$w': $err"; return;; esac
    done
    ok "$name: $err"
}

out="$scratch/out.vdb"
expect_fail "unknown option" 2 "unknown option '--frobnicate'" -- --frobnicate 1
expect_fail "no output" 2 "--output is required" -- --shader homogeneous
expect_fail "no shader" 2 "--shader is required" -- -o "$out"
expect_fail "bad resolution" 2 "--resolution '0'" -- --shader homogeneous --resolution 0 -o "$out"
expect_fail "bad velocity" 2 "--velocity 'spin:1'|swirl:RATE" -- --shader homogeneous --velocity spin:1 -o "$out"
expect_fail "velocity short" 2 "--velocity 'uniform:1,2'" -- --shader homogeneous --velocity uniform:1,2 -o "$out"
expect_fail "velocity grid name" 2 "--grid 'vel'" -- --shader homogeneous --grid vel --velocity swirl:1 -o "$out"
expect_fail "unknown shader" 1 "no shader 'nosuch'" -- --shader nosuch -o "$out"
expect_fail "unknown parameter" 1 "no parameter 'colour'|sigma_s" -- \
    --shader homogeneous --param colour=1 -o "$out"
expect_fail "value out of range" 1 "parameter 'g'|above its maximum" -- \
    --shader homogeneous --param g=2 -o "$out"
expect_fail "malformed colour" 1 "parameter 'sigma_s'|'1,2' has 2 values" -- \
    --shader homogeneous --param sigma_s=1,2 -o "$out"
expect_fail "missing plugin" 1 "nosuch.so" -- --plugin "$scratch/nosuch.so" --shader x -o "$out"
expect_fail "missing folder" 1 "$scratch/no/dir/out.vdb" -- --shader homogeneous -o "$scratch/no/dir/out.vdb"
[ -e "$out" ] && bad "a failed run left $out" || ok "no output after failures"

# A good bake, then a failing one onto the same path: the file stays intact.
if "$dcbake" --shader homogeneous --resolution 8 -o "$out" >/dev/null; then
    before=$(sha256sum < "$out")
    "$dcbake" --shader homogeneous --param lower=2,2,2 -o "$out" >/dev/null 2>&1
    [ "$(sha256sum < "$out")" = "$before" ] && ok "failed bake keeps the previous file" \
        || bad "failed bake changed $out"
else bad "homogeneous bake failed"; fi
leftovers=$(find "$scratch" -name '*.tmp-*' | wc -l)
[ "$leftovers" -eq 0 ] && ok "no temporary files left" || bad "$leftovers temporary files left"

echo "$suite $passed $failed 0" > "$results/$suite.result"
echo "$suite: $passed passed, $failed failed"
[ "$failed" -eq 0 ]
