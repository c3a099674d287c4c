cmake_minimum_required(VERSION 3.20)
project(railcal VERSION 0.1.0 LANGUAGES C)

set(CMAKE_C_STANDARD 11)
set(CMAKE_C_STANDARD_REQUIRED ON)
set(CMAKE_C_EXTENSIONS OFF)
# no RPATH in the build tree either: the libraries are the system's (Debian's
# packages, found by the loader's cache). CMake's build RPATH ended in an empty
# entry (its padding for the rewrite at install), and an empty entry is the
# working directory: a file there named like a library was loaded in place of
# the system's (tests/app/test_runpath.sh)
set(CMAKE_BUILD_WITH_INSTALL_RPATH ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "build type" FORCE)
endif()

option(RAILCAL_WERROR "treat warnings as errors" OFF)
option(RAILCAL_SANITIZE "build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(RAILCAL_LTO "link-time optimization (off: faster rebuilds while developing)" ON)

# reproducible numbers: no contraction into fma, never -ffast-math
add_compile_options(-ffp-contract=off -fno-fast-math -Wall -Wextra -pedantic
                    -Wmissing-prototypes -Wshadow -Wstrict-prototypes)
# gcc's "the ABI for passing parameters with 32-byte alignment has changed in
# GCC 4.6" is a note about calls between code built with and without AVX; the
# lane kernels pass their vectors only among functions of one target: no warning
add_compile_options(-Wno-psabi)
add_compile_definitions(_POSIX_C_SOURCE=200809L)
if(RAILCAL_WERROR)
  add_compile_options(-Werror)
endif()
if(RAILCAL_SANITIZE)
  # gcc 12's -Wformat-truncation and -Wrestrict judge buffer sizes in the
  # unoptimized instrumented code that the Release build does not see: warn, do
  # not fail (the tree builds without one; a new one is a real cut: fix it)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer
                      -fno-sanitize-recover=all -Wno-error=format-truncation
                      -Wno-error=restrict)
  add_link_options(-fsanitize=address,undefined)
endif()

# link-time optimization: the step calls across core/ files inline
include(CheckIPOSupported)
check_ipo_supported(RESULT RAILCAL_IPO OUTPUT ipo_msg)
if(RAILCAL_IPO AND RAILCAL_LTO AND NOT RAILCAL_SANITIZE)
  set(CMAKE_INTERPROCEDURAL_OPTIMIZATION ON)
  # the objects carry machine code too: the test programs link it without LTO
  # (tests/CMakeLists.txt; an LTO link of each of ~100 tests was most of the build).
  # gcc 12 judges that machine code (which slim LTO objects never showed it) with a
  # few false maybe-uninitialized and format-truncation warnings: warn, do not fail
  if(CMAKE_C_COMPILER_ID STREQUAL "GNU")
    add_compile_options(-ffat-lto-objects -Wno-error=maybe-uninitialized
                        -Wno-error=format-truncation)
  endif()
endif()

find_package(PkgConfig REQUIRED)
pkg_check_modules(YAML REQUIRED IMPORTED_TARGET yaml-0.1)
find_library(MATH_LIB m)
find_path(RANDOM123_INCLUDE Random123/philox.h REQUIRED)
pkg_check_modules(GSL REQUIRED IMPORTED_TARGET gsl)
pkg_check_modules(SQLITE REQUIRED IMPORTED_TARGET sqlite3)
find_package(OpenMP REQUIRED COMPONENTS C)
find_package(Threads REQUIRED)

# build flags recorded in results for provenance
set(RAILCAL_BUILD_FLAGS "${CMAKE_BUILD_TYPE} ${CMAKE_C_FLAGS} ${CMAKE_C_FLAGS_${CMAKE_BUILD_TYPE}} -ffp-contract=off")
string(STRIP "${RAILCAL_BUILD_FLAGS}" RAILCAL_BUILD_FLAGS)

# params: the parameter table, units, YAML loading, validation, dump, and the
# compile step from a parameter set to the core model
add_library(rc_params STATIC
  params/rc_check.c
  params/rc_compile.c
  params/rc_units.c
  params/rc_params.c
  params/rc_yaml.c
  params/rc_yaml_values.c
  params/rc_yaml_keys.c
  params/rc_yaml_file.c
  params/rc_yaml_section.c
  params/rc_spread.c
  params/rc_tune_spec.c
  params/rc_tune_options.c
  params/rc_tune_tunables.c
  params/rc_tune_points.c
  params/rc_tune_constraints.c
  params/rc_cycle.c
  params/rc_path.c)
target_include_directories(rc_params PUBLIC ${CMAKE_SOURCE_DIR})
target_link_libraries(rc_params PUBLIC rc_core PkgConfig::YAML PkgConfig::GSL ${MATH_LIB})

# core: the lean fixed-step engine (no I/O, no allocation in the step); the ground
# floor, it links nothing of railcal
add_library(rc_core STATIC
  core/rc_enums.c
  core/rc_status.c
  core/rc_model.c
  core/rc_actuator.c
  core/rc_controller.c
  core/rc_plant.c
  core/rc_metrics.c
  core/rc_sim.c
  core/rc_lanes.c
  core/rc_lanes_group.c
  core/rc_lanes_p2.c
  core/rc_lanes_contact.c
  core/rc_lanes8.c
  core/rc_bench_floor.c)
target_include_directories(rc_core PUBLIC ${CMAKE_SOURCE_DIR} ${RANDOM123_INCLUDE})
target_link_libraries(rc_core PUBLIC ${MATH_LIB})

# batch: sampling plans, statistics, the OpenMP sweep engine
add_library(rc_batch STATIC
  batch/rc_sampler.c
  batch/rc_stats.c
  batch/rc_strata.c
  batch/rc_sweep.c
  batch/rc_pages.c
  batch/rc_batch.c
  batch/rc_mpi.c
  batch/rc_summary.c
  batch/rc_summary_store.c
  batch/rc_summary_print.c
  batch/rc_blocking.c
  batch/rc_cycle_study.c
  batch/rc_cycle_study_summary.c
  batch/rc_cycle_study_tally.c
  batch/rc_sobol.c
  batch/rc_sobol_study.c
  batch/rc_subset.c
  batch/rc_rare_study.c)
target_include_directories(rc_batch PUBLIC ${CMAKE_SOURCE_DIR} ${RANDOM123_INCLUDE})
target_link_libraries(rc_batch PUBLIC rc_results rc_core rc_params PkgConfig::GSL
                      OpenMP::OpenMP_C Threads::Threads ${MATH_LIB})

# MPI sweeps (mpirun -n P railcal batch, batch/rc_mpi.h): AUTO builds them when
# CMake's FindMPI finds an MPI (Debian: libopenmpi-dev), ON requires it, OFF never
set(RAILCAL_MPI AUTO CACHE STRING "MPI sweeps: AUTO (when found), ON or OFF")
if(NOT RAILCAL_MPI STREQUAL "OFF")
  if(RAILCAL_MPI STREQUAL "ON")
    find_package(MPI REQUIRED COMPONENTS C)
  else()
    find_package(MPI COMPONENTS C)
  endif()
  if(MPI_C_FOUND)
    target_link_libraries(rc_batch PUBLIC MPI::MPI_C)
    target_compile_definitions(rc_batch PUBLIC RAILCAL_MPI)
  endif()
endif()

# results: the SQLite store and CSV export (below batch)
add_library(rc_results STATIC results/rc_store_open.c results/rc_store_create.c
                              results/rc_store_resume.c results/rc_store_append.c
                              results/rc_store_batch.c
                              results/rc_store_read.c results/rc_store_export.c
                              results/rc_store_report.c results/rc_tune_store.c
                              results/rc_merge.c results/rc_json.c
                              results/rc_tally.c results/rc_rare_store.c
                              results/rc_percent.c results/rc_run_study.c
                              results/rc_study_lines.c)
target_include_directories(rc_results PUBLIC ${CMAKE_SOURCE_DIR})
target_link_libraries(rc_results PUBLIC rc_core rc_params PkgConfig::SQLITE ${MATH_LIB})

# optimize/ (railcal tune) and the reports (railcal report, plot) declare their
# libraries in their own files
include(${CMAKE_SOURCE_DIR}/optimize/optimize.cmake)
include(${CMAKE_SOURCE_DIR}/report/report.cmake)
# the rare-event report section (railcal rare)
target_sources(rc_report PRIVATE report/rc_report_rare.c)
# the drive-cycle report section (railcal cycle)
target_sources(rc_report PRIVATE report/rc_report_cycle.c)

add_executable(railcal
  app/railcal.c
  app/rc_cli.c
  app/rc_cli_sim.c
  app/rc_cli_params.c
  app/rc_cli_bench.c
  app/rc_cli_batch.c
  app/rc_cli_merge.c
  app/rc_cli_tune.c
  app/rc_cli_report.c
  app/rc_cli_cycle.c
  app/rc_cli_rare.c)
target_link_libraries(railcal PRIVATE rc_optimize rc_report rc_batch rc_results rc_core rc_params)
target_compile_definitions(railcal PRIVATE
  RAILCAL_VERSION="${PROJECT_VERSION}"
  RAILCAL_BUILD_FLAGS="${RAILCAL_BUILD_FLAGS}")

# `cmake --install build` puts railcal on the PATH (CMAKE_INSTALL_PREFIX, by
# default /usr/local: bin/railcal) with its shipped parameter files and docs
include(GNUInstallDirs)
install(TARGETS railcal RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
# every directory a shipped file refers to (a scenario's ../cycles/*.csv, a
# validation file's ../scenarios/*.yaml), so installed files run as in a clone
install(DIRECTORY params/scenarios params/cycles params/validation
        DESTINATION ${CMAKE_INSTALL_DATADIR}/railcal/params)
install(FILES params/thesis.yaml DESTINATION ${CMAKE_INSTALL_DATADIR}/railcal/params)
install(DIRECTORY docs/ DESTINATION ${CMAKE_INSTALL_DOCDIR})
# an installed railcal finds the shipped parameter files beside itself (any prefix)
file(RELATIVE_PATH RAILCAL_BIN_TO_PARAMS ${CMAKE_INSTALL_FULL_BINDIR}
     ${CMAKE_INSTALL_FULL_DATADIR}/railcal/params)
target_compile_definitions(railcal PRIVATE RAILCAL_BIN_TO_PARAMS="${RAILCAL_BIN_TO_PARAMS}")

include(CTest)
if(BUILD_TESTING)
  add_subdirectory(tests)
endif()
