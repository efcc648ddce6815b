#!/usr/bin/env bash
# Runs the libFuzzer targets built by fuzz/build.sh, each for SECONDS, from the seed corpus
# (written from SENSORKIT_DATA by the seed_corpus binary) into fuzz/corpus/<target>.
# Limits: 1 s per input (-timeout), 1 GB of memory (-rss_limit_mb, -malloc_limit_mb).
# Crashes land in fuzz/artifacts/<target>/, logs with the final stats in fuzz/logs/<target>.log.
# Usage: fuzz/run.sh SECONDS [TARGET…] (default: all). Exit 1 when any target found a crash.
set -uo pipefail
cd "$(dirname "$0")"
seconds=${1:?usage: run.sh SECONDS [TARGET…]}
shift
targets=("$@")
if [ ${#targets[@]} -eq 0 ]; then
  targets=($(ls fuzz_targets | sed "s/\.rs$//"))
fi
bin=target/$(rustc -vV | sed -n "s/^host: //p")/release
mkdir -p corpus logs
# The seed writer is a plain build: it shares the repository's target folder.
cargo run --quiet --target-dir ../target --bin seed_corpus -- corpus "${targets[@]}" >/dev/null
status=0
for t in "${targets[@]}"; do
  mkdir -p "artifacts/$t"
  "$bin/$t" "corpus/$t" -max_total_time="$seconds" -timeout=1 -rss_limit_mb=1024 -malloc_limit_mb=1024 \
    -max_len=65536 -print_final_stats=1 -artifact_prefix="artifacts/$t/" >"logs/$t.log" 2>&1
  rc=$?
  execs=$(sed -n 's/^stat::number_of_executed_units: *//p' "logs/$t.log")
  cov=$(grep -o 'cov: [0-9]*' "logs/$t.log" | tail -1)
  echo "$t: exit $rc, $execs executions, $cov"
  [ $rc -eq 0 ] || status=1
done
exit $status
