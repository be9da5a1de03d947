# The input readers behind one entry point each (entry_points.hpp): the libFuzzer targets call
# them (JAMSCALE_FUZZ, preset `fuzz`, scripts/fuzz: a job of its own, not a ctest), and the corpus
# replay test of every build feeds them tests/corpus/<target>/ so that CI guards the findings.
add_library(jamscale_fuzz_entry STATIC entry_points.cpp)
target_include_directories(jamscale_fuzz_entry PUBLIC .)
target_link_libraries(jamscale_fuzz_entry PUBLIC jamscale_sim_app jamscale::analysis)
target_compile_definitions(jamscale_fuzz_entry PRIVATE
                           JAMSCALE_FUZZ_CHECKPOINT_SCENE="${PROJECT_SOURCE_DIR}/tests/fuzz/checkpoint-scene.toml")

jamscale_add_boost_test(NAME fuzz_corpus_replay_test SOURCES corpus_replay_test.cpp
                        LIBS jamscale_fuzz_entry LABELS unit)
target_compile_definitions(fuzz_corpus_replay_test PRIVATE JAMSCALE_CORPUS_DIR="${PROJECT_SOURCE_DIR}/tests/corpus")

if(JAMSCALE_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "JAMSCALE_FUZZ needs clang (libFuzzer): cmake --preset fuzz")
  endif()
  foreach(target scene xyz tsv checkpoint)
    add_executable(fuzz_${target} target.cpp)
    target_compile_definitions(fuzz_${target} PRIVATE JAMSCALE_FUZZ_TARGET=${target})
    target_link_libraries(fuzz_${target} PRIVATE jamscale_fuzz_entry)
    target_link_options(fuzz_${target} PRIVATE -fsanitize=fuzzer)
  endforeach()
endif()
