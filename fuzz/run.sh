#!/usr/bin/env bash
# Runs the libFuzzer targets built by fuzz/build.sh, each for SECONDS, from the seed corpus
# (written from SENSORKIT_DATA by the seed_corpus binary) into fuzz/corpus/<target>.
# Limits: 1 s per input (-timeout), 1 GB of memory (-rss_limit_mb, -malloc_limit_mb).
# Crashes land in fuzz/artifacts/<target>/, logs with the final stats in fuzz/logs/<target>.log.
# Usage: fuzz/run.sh [--cpu] SECONDS [TARGET…] (default: all). Exit 1 when any target found a crash.
# SECONDS is wall time, or with --cpu the CPU time of the fuzzing process (user + system, read
# from /proc every 5 s; the target is then stopped with SIGINT, which libFuzzer ends with its
# final stats), so that a target gets its full budget on a shared machine.
set -uo pipefail
cd "$(dirname "$0")"
cpu_mode=0
if [ "${1:-}" = "--cpu" ]; then cpu_mode=1; shift; fi
seconds=${1:?usage: run.sh [--cpu] SECONDS [TARGET…]}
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
  wall=$seconds
  [ $cpu_mode -eq 1 ] && wall=$((seconds * 50))
  hz=$(getconf CLK_TCK)
  used=0 execs=0 segment=0 rc=0
  while :; do
    segment=$((segment + 1))
    log="logs/$t.log"
    [ $segment -gt 1 ] && log="logs/$t.$segment.log"
    "$bin/$t" "corpus/$t" -max_total_time="$wall" -timeout=1 -rss_limit_mb=1024 -malloc_limit_mb=1024 \
      -max_len=65536 -print_final_stats=1 -artifact_prefix="artifacts/$t/" >"$log" 2>&1 &
    pid=$!
    ticks=0
    if [ $cpu_mode -eq 1 ]; then
      while kill -0 "$pid" 2>/dev/null; do
        now=$(awk '{print $14 + $15}' "/proc/$pid/stat" 2>/dev/null || echo 0)
        [ "$now" -gt "$ticks" ] && ticks=$now
        if [ $((used + ticks)) -ge $((seconds * hz)) ]; then kill -INT "$pid"; break; fi
        sleep 5
      done
    fi
    wait "$pid"
    rc=$?
    used=$((used + ticks))
    n=$(sed -n "s/^stat::number_of_executed_units: *//p" "$log" | head -1)
    execs=$((execs + ${n:-0}))
    [ $cpu_mode -eq 1 ] || break
    # 72 is libFuzzer's exit code after SIGINT: the CPU budget was used up.
    if [ $rc -eq 72 ]; then rc=0; break; fi
    # 70 is a timeout. libFuzzer's timeout is wall time, which a fuzzer at low priority on a busy
    # machine can exceed without any hang: replay the input alone and judge it by its CPU time.
    art=$(ls -t "artifacts/$t"/timeout-* 2>/dev/null | head -1)
    [ $rc -eq 70 ] && [ -n "$art" ] || break
    cpu_ms=$(python3 -c 'import resource, subprocess, sys
subprocess.run(sys.argv[1:], stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, timeout=30)
r = resource.getrusage(resource.RUSAGE_CHILDREN)
print(int((r.ru_utime + r.ru_stime) * 1000))' "$bin/$t" "$art" 2>/dev/null || echo 99999)
    [ "$cpu_ms" -lt 1000 ] || break
    echo "$t: the timeout input replays in $cpu_ms ms of CPU (a starved process, not a hang): fuzzing on"
    mv "$art" "logs/$t.starved-$segment"
  done
  cov=$(grep -o 'cov: [0-9]*' "$log" | tail -1)
  note=""
  [ $cpu_mode -eq 1 ] && note=", $((used / hz)) s CPU in $segment run(s)"
  echo "$t: exit $rc, $execs executions, $cov$note"
  [ $rc -eq 0 ] || status=1
done
exit $status
