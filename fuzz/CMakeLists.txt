# fuzz/CMakeLists.txt - the libFuzzer harnesses, a build of its own (clang):
#   CC=clang cmake -S fuzz -B build-fuzz && cmake --build build-fuzz
# scripts/fuzz.sh does this and runs them. It compiles every core/ and params/
# source (by glob, so files moving between the two stay covered) with
# -fsanitize=fuzzer-no-link,address,undefined; the harnesses link libFuzzer.
cmake_minimum_required(VERSION 3.20)
project(railcal_fuzz LANGUAGES C)

if(NOT CMAKE_C_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "the fuzz build needs clang (libFuzzer): CC=clang cmake -S fuzz ...")
endif()

set(CMAKE_C_STANDARD 11)
set(CMAKE_C_STANDARD_REQUIRED ON)
set(CMAKE_C_EXTENSIONS OFF)
get_filename_component(RC_ROOT "${CMAKE_CURRENT_SOURCE_DIR}/.." ABSOLUTE)

option(RAILCAL_WERROR "treat warnings as errors" OFF)
set(RC_SAN -fsanitize=address,undefined -fno-sanitize-recover=all)
add_compile_options(-g -O1 -fno-omit-frame-pointer -ffp-contract=off -fno-fast-math
                    -Wall -Wextra -pedantic -Wmissing-prototypes -Wshadow
                    -Wstrict-prototypes ${RC_SAN})
add_compile_definitions(_POSIX_C_SOURCE=200809L)
if(RAILCAL_WERROR)
  add_compile_options(-Werror)
endif()

find_package(PkgConfig REQUIRED)
pkg_check_modules(YAML REQUIRED IMPORTED_TARGET yaml-0.1)
pkg_check_modules(GSL REQUIRED IMPORTED_TARGET gsl)
find_path(RANDOM123_INCLUDE Random123/philox.h REQUIRED)
find_library(MATH_LIB m)

# the code under test, with coverage instrumentation
file(GLOB RC_FUZZ_SOURCES CONFIGURE_DEPENDS ${RC_ROOT}/core/*.c ${RC_ROOT}/params/*.c)
add_library(rc_fuzz_core STATIC ${RC_FUZZ_SOURCES})
target_compile_options(rc_fuzz_core PRIVATE -fsanitize=fuzzer-no-link)
target_include_directories(rc_fuzz_core PUBLIC ${RC_ROOT} ${RANDOM123_INCLUDE})
target_link_libraries(rc_fuzz_core PUBLIC PkgConfig::YAML PkgConfig::GSL ${MATH_LIB})

add_library(rc_fuzz_sandbox STATIC rc_fuzz_sandbox.c)
target_compile_options(rc_fuzz_sandbox PRIVATE -fsanitize=fuzzer-no-link)
target_compile_definitions(rc_fuzz_sandbox PRIVATE RC_SOURCE_DIR="${RC_ROOT}")
target_link_libraries(rc_fuzz_sandbox PUBLIC rc_fuzz_core)

# rc_fuzz_harness(<name>): fuzz_<name> from fuzz_<name>.c, the loader's fopen
# confined to the sandbox (rc_fuzz_sandbox.h)
function(rc_fuzz_harness name)
  add_executable(fuzz_${name} fuzz_${name}.c)
  target_compile_options(fuzz_${name} PRIVATE -fsanitize=fuzzer)
  target_link_options(fuzz_${name} PRIVATE -fsanitize=fuzzer ${RC_SAN} -Wl,--wrap=fopen)
  target_link_libraries(fuzz_${name} PRIVATE rc_fuzz_sandbox rc_fuzz_core)
endfunction()
rc_fuzz_harness(params)
rc_fuzz_harness(set)

# the dictionary generator (no libFuzzer main)
add_executable(gen_dict gen_dict.c)
target_link_options(gen_dict PRIVATE ${RC_SAN})
target_link_libraries(gen_dict PRIVATE rc_fuzz_core)
