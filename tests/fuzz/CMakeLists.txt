# libFuzzer harnesses for every parser (configure with the `sanitize` preset: clang, ASan + UBSan).
# One binary per parser, fuzz_<name>, from fuzz_parsers.cpp; `winnav_fuzzers` builds them all.
# scripts/fuzz.sh runs them (short in CI, long locally) on seed corpora from tests/data.
set(WINNAV_FUZZ_TARGETS connectivity r2r reverie bbox objpos roomlabels submission tsv hdf5 tokenizer json)
add_custom_target(winnav_fuzzers)
foreach(name ${WINNAV_FUZZ_TARGETS})
  add_executable(fuzz_${name} fuzz_parsers.cpp)
  target_compile_definitions(fuzz_${name} PRIVATE WINNAV_FUZZ_TARGET="${name}")
  target_compile_options(fuzz_${name} PRIVATE -fsanitize=fuzzer)
  target_link_options(fuzz_${name} PRIVATE -fsanitize=fuzzer)
  target_link_libraries(fuzz_${name} PRIVATE winnav_eval winnav_features winnav_text ${HDF5_C_LIBRARIES})
  add_dependencies(winnav_fuzzers fuzz_${name})
endforeach()
