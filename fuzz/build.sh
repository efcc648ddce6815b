#!/usr/bin/env bash
# Builds the libFuzzer targets on the stable toolchain: SanitizerCoverage through LLVM flags
# that stable rustc accepts (no sanitizer, so no nightly), with debug assertions and overflow
# checks on, into fuzz/target. Usage: fuzz/build.sh [TARGET…] (default: all).
set -euo pipefail
cd "$(dirname "$0")"
export RUSTFLAGS="--cfg fuzzing -Cpasses=sancov-module -Cllvm-args=-sanitizer-coverage-level=4 \
-Cllvm-args=-sanitizer-coverage-inline-8bit-counters -Cllvm-args=-sanitizer-coverage-pc-table \
-Cllvm-args=-sanitizer-coverage-trace-compares -Cdebug-assertions -Coverflow-checks"
targets=("$@")
if [ ${#targets[@]} -eq 0 ]; then
  targets=($(ls fuzz_targets | sed "s/\.rs$//"))
fi
bins=()
for t in "${targets[@]}"; do bins+=(--bin "$t"); done
# An explicit --target keeps the flags off build scripts, which have no libFuzzer to link.
cargo build --release --features libfuzzer --target-dir target --target "$(rustc -vV | sed -n "s/^host: //p")" "${bins[@]}"
