# libFuzzer harnesses of the scene loaders (WAVELUX_FUZZ=ON with clang; scripts/fuzz.sh). The
# whole build then carries ASan, UBSan and libFuzzer's coverage instrumentation.
foreach(target obj mgf json gltf glb flatland)
  add_executable(fuzz_${target} fuzz_${target}.cpp)
  target_link_libraries(fuzz_${target} PRIVATE wavelux::core)
  target_link_options(fuzz_${target} PRIVATE -fsanitize=fuzzer)
endforeach()
