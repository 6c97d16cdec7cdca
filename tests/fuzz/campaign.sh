#!/usr/bin/env bash
# campaign.sh CAMDYN [SECONDS [FIRST_SEED [DIR]]]: the fuzzer (fuzz.lua) for
# SECONDS in all, one seed a process of at most 60 s, so each finding has a
# short log to replay and a crash ends one seed, not the campaign. Prints every
# finding and crash (with its sanitizer report), then the totals; exit status
# 1 if there was any. `make fuzz SECONDS=600` runs it under ASan + UBSan.
set -u
bin=${1:?usage: campaign.sh CAMDYN [SECONDS [FIRST_SEED [DIR]]]}
total=${2:-600}
seed=${3:-$(( $(date +%s) % 100000 ))}
dir=${4:-${TMPDIR:-/tmp}/camdyn-fuzz}
here=$(cd "$(dirname "$0")" && pwd)
mkdir -p "$dir/state"
export CAMDYN_FUZZ_DIR="$dir" XDG_STATE_HOME="$dir/state"
export ASAN_OPTIONS=${ASAN_OPTIONS:-detect_leaks=1:abort_on_error=1}
export UBSAN_OPTIONS=${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}
start=$(date +%s)
seeds=0 steps=0 calls=0 findings=0 crashes=0
while :; do
  left=$(( total - ($(date +%s) - start) ))
  (( left > 0 )) || break
  slice=$(( left < 60 ? left : 60 ))
  err="$dir/fuzz-$seed.err"
  # a hang is a finding too: the watchdog gives each slice 4 times its length
  timeout -s KILL $(( slice * 4 + 60 )) "$bin" "$here/fuzz.lua" --seed "$seed" --seconds "$slice" \
    --log "$dir/fuzz-$seed.log" --slow "${FUZZ_SLOW:-60}" --quiet >/dev/null 2>"$err"
  rc=$?
  seeds=$((seeds + 1))
  line=$(grep '^fuzz: seed' "$err" | tail -1)
  if [[ $line =~ ([0-9]+)\ steps,\ ([0-9]+)\ calls ]]; then
    steps=$((steps + BASH_REMATCH[1])); calls=$((calls + BASH_REMATCH[2]))
  fi
  if (( rc == 1 )); then
    findings=$((findings + $(grep -c '^FINDING' "$err")))
    grep -A2 '^FINDING' "$err"
  elif (( rc != 0 )); then
    crashes=$((crashes + 1))
    last=$(tail -1 "$dir/fuzz-$seed.log" | cut -f1)
    echo "CRASH seed $seed (exit $rc) at step $last: $(tail -1 "$dir/fuzz-$seed.log" | cut -f4 | cut -c1-300)"
    grep -E 'ERROR: |SUMMARY|runtime error|^    #[0-9] ' "$err" | head -20
    echo "  replay: $bin $here/fuzz.lua --replay $dir/fuzz-$seed.log"
    # the steps the crashed process ran count too
    n=$(grep -c $'\tC\t\|\tK\t' "$dir/fuzz-$seed.log"); calls=$((calls + n)); steps=$((steps + last))
  fi
  seed=$((seed + 1))
done
echo "fuzz campaign: $seeds seeds, $steps steps, $calls calls in $(( $(date +%s) - start )) s: $findings findings, $crashes crashes (logs in $dir)"
(( findings == 0 && crashes == 0 ))
