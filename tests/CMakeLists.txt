# one cmocka executable per source file: tests/<folder>/test_<file>.c
find_library(CMOCKA_LIB cmocka REQUIRED)
set(RC_TESTS_DIR ${CMAKE_CURRENT_SOURCE_DIR})
# the longest tests start first (COST: seconds measured in .ci/run, docs/testing.md),
# so that ctest -j2 does not end with one core idle behind a long test
include(${RC_TESTS_DIR}/cost.cmake)
rc_defer_costs()

# test programs link the libraries' machine code without LTO: railcal is the LTO
# program (golden/outputs, docs/examples and the CLI tests run it); an LTO link of
# every test re-optimized the libraries ~100 times (3/4 of the Release build's time);
# -ffp-contract=off and no -ffast-math: the same numbers with or without it
function(rc_test_no_lto target)
  if(CMAKE_INTERPROCEDURAL_OPTIMIZATION AND CMAKE_C_COMPILER_ID STREQUAL "GNU")
    set_target_properties(${target} PROPERTIES INTERPROCEDURAL_OPTIMIZATION OFF)
    target_link_options(${target} PRIVATE -fno-lto)
  endif()
endfunction()

# rc_add_test(<folder> <name> <libs...>) builds tests/<folder>/test_<name>.c; every
# test links rc_params too, for the fixture that loads a model from a parameter
# file (tests/util/rc_fixture.h)
function(rc_add_test folder name)
  set(target test_${folder}_${name})
  add_executable(${target} ${RC_TESTS_DIR}/${folder}/test_${name}.c)
  target_include_directories(${target} PRIVATE ${CMAKE_SOURCE_DIR} ${RC_TESTS_DIR})
  target_link_libraries(${target} PRIVATE ${ARGN} rc_params ${CMOCKA_LIB})
  # _XOPEN_SOURCE: nftw, for the fixtures' removal of their directories (tests/util/rc_tmpdir.h)
  target_compile_definitions(${target} PRIVATE
    _XOPEN_SOURCE=700
    RC_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
    RC_BINARY_DIR="${CMAKE_BINARY_DIR}"
    RC_RAILCAL_EXE="$<TARGET_FILE:railcal>")
  rc_test_no_lto(${target})
  rc_defer_costs()
  add_test(NAME ${folder}/${name} COMMAND ${target})
  set_tests_properties(${folder}/${name} PROPERTIES
    WORKING_DIRECTORY ${CMAKE_SOURCE_DIR}
    ENVIRONMENT "CMOCKA_MESSAGE_OUTPUT=stdout")
endfunction()

foreach(folder params core batch results optimize report app)
  add_subdirectory(${folder})
endforeach()

# the parameter reference in docs/ is the output of `railcal params keys`
add_test(NAME docs/parameters
  COMMAND sh -c "$<TARGET_FILE:railcal> params keys | diff -u docs/parameters.md -"
  WORKING_DIRECTORY ${CMAKE_SOURCE_DIR})

# the options table of docs/tune.md is the output of `railcal params keys tune`
add_test(NAME docs/tune
  COMMAND sh -c "$<TARGET_FILE:railcal> params keys tune > ${CMAKE_CURRENT_BINARY_DIR}/tune_keys.md && sed -n '/^| key | unit | default | meaning |$/,/^$/p' docs/tune.md | sed '/^$/d' | diff -u - ${CMAKE_CURRENT_BINARY_DIR}/tune_keys.md"
  WORKING_DIRECTORY ${CMAKE_SOURCE_DIR})

# the whole-program checks, not in sanitizer or unoptimized builds (minutes there).
# golden outputs: every sim/trace of the shipped scenarios, both shipped sweeps and a
# short tune, byte for byte against tests/golden/ (scripts/golden.sh; ~15 s at Release)
if(NOT RAILCAL_SANITIZE AND CMAKE_BUILD_TYPE MATCHES "^(Release|RelWithDebInfo|MinSizeRel)$")
  add_test(NAME golden/outputs
    COMMAND bash ${CMAKE_SOURCE_DIR}/scripts/golden.sh --check $<TARGET_FILE:railcal>
    WORKING_DIRECTORY ${CMAKE_SOURCE_DIR})
  set_tests_properties(golden/outputs PROPERTIES TIMEOUT 300)

  # the validation study of docs/validation.md: its commands at small size, every
  # number within the tolerance stated beside it (scripts/validate.sh regenerates the
  # page; ~15 s of CPU at Release)
  add_test(NAME docs/validation
    COMMAND bash ${CMAKE_SOURCE_DIR}/scripts/validate.sh --check $<TARGET_FILE:railcal>
    WORKING_DIRECTORY ${CMAKE_SOURCE_DIR})
  set_tests_properties(docs/validation PROPERTIES TIMEOUT 300)

  # the docs that run: every ```sh block of README.md and docs/*.md, from a scratch
  # copy of the repository with the built railcal as build/railcal (they run the
  # documented sizes as written: minutes under a sanitizer, so optimized builds only)
  add_test(NAME docs/examples
    COMMAND ${RC_TESTS_DIR}/docs/run_examples.sh ${CMAKE_SOURCE_DIR} $<TARGET_FILE:railcal>
    WORKING_DIRECTORY ${CMAKE_SOURCE_DIR})
  set_tests_properties(docs/examples PROPERTIES TIMEOUT 1200)
endif()

# the checks of scripts alone (text of the sources, the python numpy model) run no
# railcal code that the sanitizer build could check: Release builds only. (The numpy
# test's railcal run is a 40-sample batch, which app/cli_batch and batch/ run under
# the sanitizers.)
if(NOT RAILCAL_SANITIZE)
# every mutant of scripts/mutants.tsv still finds its text exactly once (a change
# that moves a mutated expression updates the list; CI's mutants would call it STALE)
add_test(NAME scripts/mutants
  COMMAND bash ${CMAKE_SOURCE_DIR}/scripts/mutate.sh --check
  WORKING_DIRECTORY ${CMAKE_SOURCE_DIR})

# scripts/shape.py: its rules on small fixture trees with known breaches
# (tests/scripts/shape_fixture.sh), and on the repository itself
add_test(NAME scripts/shape_fixture
  COMMAND bash ${CMAKE_SOURCE_DIR}/tests/scripts/shape_fixture.sh
  WORKING_DIRECTORY ${CMAKE_SOURCE_DIR})
add_test(NAME scripts/shape
  COMMAND python3 ${CMAKE_SOURCE_DIR}/scripts/shape.py
  WORKING_DIRECTORY ${CMAKE_SOURCE_DIR})

# scripts/bench_numpy_lockstep.py (the numpy yardstick of docs/performance.md): its
# model equals railcal bit for bit on a small sweep holding every outcome it covers;
# SKIP where /usr/bin/python3 has no numpy (~10 s of CPU)
add_test(NAME scripts/numpy_lockstep
  COMMAND bash ${RC_TESTS_DIR}/scripts/numpy_lockstep.sh $<TARGET_FILE:railcal>
  WORKING_DIRECTORY ${CMAKE_SOURCE_DIR})
set_tests_properties(scripts/numpy_lockstep PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 600)

# scripts/bench_threads.sh (2 threads against 1, docs/performance.md): its ratios,
# summary and argument errors on a 300-sample sweep
add_test(NAME scripts/bench_threads
  COMMAND bash ${RC_TESTS_DIR}/scripts/bench_threads.sh $<TARGET_FILE:railcal>
  WORKING_DIRECTORY ${CMAKE_SOURCE_DIR})
endif()

