# The libFuzzer harnesses (docs/fuzzing.md): (a) diagram load + validate + compile, (b) parameter
# expressions, (c) the co-simulation frame decoder, handshake and server. With AEROBLOCKS_FUZZ
# (clang, scripts/fuzz configures build-fuzz/) each is a libFuzzer binary NAME_fuzzer; in every
# other build the same source is linked with replay_main.cc into NAME_fuzz_replay, and the test
# fuzz_corpus_NAME feeds it every file of corpus/NAME/ (seeds and regression inputs).
set(fuzz_corpus ${CMAKE_CURRENT_SOURCE_DIR}/corpus)

function(aeroblocks_add_fuzzer name)
  if(AEROBLOCKS_FUZZ)
    add_executable(${name}_fuzzer ${name}_fuzzer.cc)
    target_link_options(${name}_fuzzer PRIVATE -fsanitize=fuzzer)
    set(target ${name}_fuzzer)
  else()
    add_executable(${name}_fuzz_replay ${name}_fuzzer.cc replay_main.cc)
    add_test(NAME fuzz_corpus_${name} COMMAND ${name}_fuzz_replay ${fuzz_corpus}/${name})
    set_tests_properties(fuzz_corpus_${name} PROPERTIES LABELS default TIMEOUT 300)
    set(target ${name}_fuzz_replay)
  endif()
  target_link_libraries(${target} PRIVATE ${ARGN})
endfunction()

aeroblocks_add_fuzzer(diagram aeroblocks_blocks)
aeroblocks_add_fuzzer(expression aeroblocks_runtime)
aeroblocks_add_fuzzer(cosim aeroblocks_blocks aeroblocks_cosim)

# Writes the co-simulation seeds (binary frames, with the parameter hashes this version
# computes) into corpus/cosim/: `cosim_seeds fuzz/corpus/cosim`. Not a test.
if(NOT AEROBLOCKS_FUZZ)
  add_executable(cosim_seeds cosim_seeds.cc)
  target_link_libraries(cosim_seeds PRIVATE aeroblocks_blocks aeroblocks_cosim)
endif()
