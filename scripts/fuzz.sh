#!/usr/bin/env bash
# Fuzzes every scene loader with libFuzzer for SECONDS each (default 60): OBJ + MTL, MGF, JSON,
# glTF (.gltf text and .glb containers) and flatland JSON, from the seed corpus in
# tests/fuzz/corpus/. Builds the harnesses with clang, AddressSanitizer and
# UndefinedBehaviorSanitizer in build-fuzz/. Fails on the first crash, leak, sanitizer report,
# timeout (10 s for one input) or allocation past 2 GB; the input that did it is left in
# build-fuzz/findings/. Usage: scripts/fuzz.sh [SECONDS] [TARGET...]
set -euo pipefail
cd "$(dirname "$0")/.."
seconds="${1:-60}"
shift || true
targets=("$@")
[ "${#targets[@]}" -gt 0 ] || targets=(obj mgf json gltf glb flatland)
CC=clang CXX=clang++ cmake -S . -B build-fuzz -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DWAVELUX_FUZZ=ON -DWAVELUX_BUILD_TESTS=OFF -DWAVELUX_WERROR=OFF >/dev/null
cmake --build build-fuzz -j2 --target "${targets[@]/#/fuzz_}"
mkdir -p build-fuzz/findings
for t in "${targets[@]}"; do
  # New inputs go to build-fuzz/corpus/$t, so the shipped seeds stay as they are.
  mkdir -p "build-fuzz/corpus/$t"
  echo "+ fuzz_$t for ${seconds} s"
  ASAN_OPTIONS=detect_leaks=1 UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 \
    "build-fuzz/tests/fuzz/fuzz_$t" -max_total_time="$seconds" -timeout=10 -rss_limit_mb=2048 \
    -max_len=65536 -print_final_stats=1 -artifact_prefix="build-fuzz/findings/$t-" \
    "build-fuzz/corpus/$t" "tests/fuzz/corpus/$t"
done
