# libFuzzer targets (label "fuzz"; clang only, with BIOMORPH_BUILD_FUZZERS=ON, which compiles the
# whole build with coverage instrumentation; with BIOMORPH_SANITIZE=ON they run under ASan+UBSan):
#   fuzz_config        the plugins' and the controller's configuration readers, through MuJoCo's loader
#   fuzz_command_line  the program's argument handling (cli/command_line.cc)
#   fuzz_mjcf_override --set on a model file's text (plugin/mujoco/mjcf_override.cc)
# corpus/<target>/ holds the seeds (seed_*, from the repository's models and the README's command
# lines) and a reproducer of every bad input found so far (regression_*). ctest runs each target
# once over its corpus; .ci/run then fuzzes each for a bounded time:
#   build-asan/tests/fuzz/fuzz_config -max_total_time=60 <scratch copy of corpus/config>
if(NOT BIOMORPH_BUILD_FUZZERS)
  return()
endif()
find_package(CLI11 REQUIRED)

function(biomorph_add_fuzzer name)
  cmake_parse_arguments(F "" "CORPUS" "SOURCES;LINK" ${ARGN})
  add_executable(${name} ${F_SOURCES})
  target_include_directories(${name} PRIVATE ${BIOMORPH_SOURCE_ROOT})
  target_link_libraries(${name} PRIVATE ${F_LINK})
  target_compile_options(${name} PRIVATE -fsanitize=fuzzer)
  target_link_options(${name} PRIVATE -fsanitize=fuzzer)
  add_test(NAME fuzz.${name}_corpus_runs_clean
           COMMAND ${name} -runs=0 ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${F_CORPUS})
  set_tests_properties(fuzz.${name}_corpus_runs_clean PROPERTIES LABELS fuzz TIMEOUT 300)
  set_property(GLOBAL APPEND PROPERTY BIOMORPH_TESTS_fuzz ${name})
endfunction()

biomorph_add_fuzzer(fuzz_config SOURCES config_fuzzer.cc LINK biomorph_controller CORPUS config)
biomorph_add_fuzzer(fuzz_command_line SOURCES command_line_fuzzer.cc ${BIOMORPH_SOURCE_ROOT}/cli/command_line.cc
                    LINK biomorph_plugin CLI11::CLI11 CORPUS command_line)
target_compile_definitions(fuzz_command_line PRIVATE BIOMORPH_VERSION="${PROJECT_VERSION}")
biomorph_add_fuzzer(fuzz_mjcf_override SOURCES mjcf_override_fuzzer.cc LINK biomorph_plugin CORPUS mjcf_override)
get_property(fuzzers GLOBAL PROPERTY BIOMORPH_TESTS_fuzz)
add_custom_target(fuzzers DEPENDS ${fuzzers})
