#!/usr/bin/env bash
# Runs the libFuzzer targets built by fuzz/build.sh, each for SECONDS, from the seed corpus
# (written from SENSORKIT_DATA by the seed_corpus binary) into fuzz/corpus/<target>.
# Limits: 1 s per input (-timeout; with --cpu, 1 s of CPU, see below), 1 GB of memory
# (-rss_limit_mb, -malloc_limit_mb).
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
# The CPU time (ms) of one run of the target on one input.
cpu_ms_of() {
  python3 -c 'import resource, subprocess, sys
subprocess.run(sys.argv[1:], stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, timeout=60)
r = resource.getrusage(resource.RUSAGE_CHILDREN)
print(int((r.ru_utime + r.ru_stime) * 1000))' "$@" 2>/dev/null || echo 99999
}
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
    # With --cpu the wall-time limits are lenient (a low-priority fuzzer on a busy machine is
    # starved at times); every input slower than 1 s of wall time is saved and judged below by
    # its CPU time.
    limits=(-timeout=1)
    [ $cpu_mode -eq 1 ] && limits=(-timeout=10 -report_slow_units=1)
    "$bin/$t" "corpus/$t" -max_total_time="$wall" "${limits[@]}" -rss_limit_mb=1024 -malloc_limit_mb=1024 \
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
    # Slow inputs (over 1 s of wall time): a hang only when the input alone takes 1 s of CPU.
    slow=0
    for art in "artifacts/$t"/slow-unit-* "artifacts/$t"/timeout-*; do
      [ -e "$art" ] || continue
      cpu_ms=$(cpu_ms_of "$bin/$t" "$art")
      if [ "$cpu_ms" -ge 1000 ]; then
        echo "$t: $art takes $cpu_ms ms of CPU alone: a hang"
        slow=1
      else
        echo "$t: $(basename "$art") replays in $cpu_ms ms of CPU (a starved process, not a hang)"
        mv "$art" "logs/$t.slow-$(basename "$art")"
      fi
    done
    [ $slow -eq 0 ] || { rc=1; break; }
    # 72 is libFuzzer's exit code after SIGINT: the CPU budget was used up.
    if [ $rc -eq 72 ]; then rc=0; break; fi
    # 70, a timeout whose input turned out not to hang: go on with the rest of the budget.
    [ $rc -eq 70 ] || break
  done
  cov=$(grep -o 'cov: [0-9]*' "$log" | tail -1)
  note=""
  [ $cpu_mode -eq 1 ] && note=", $((used / hz)) s CPU in $segment run(s)"
  echo "$t: exit $rc, $execs executions, $cov$note"
  [ $rc -eq 0 ] || status=1
done
exit $status
