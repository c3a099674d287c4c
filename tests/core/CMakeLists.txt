rc_add_test(core enums rc_core)
rc_add_test(core status rc_core)
rc_add_test(core model rc_core)
rc_add_test(core actuator rc_core)
rc_add_test(core controller rc_core)
rc_add_test(core plant rc_core)
rc_add_test(core metrics rc_core)
rc_add_test(core sim rc_core)
rc_add_test(core lanes rc_core)
rc_add_test(core lanes_p2 rc_core)
rc_add_test(core lanes_contact rc_core)
rc_add_test(core bench_floor rc_core)
# layering: core links alone (every object of rc_core, no rc_params), and core/
# includes nothing of a layer above it
add_executable(test_core_layering ${RC_TESTS_DIR}/core/test_layering.c)
target_include_directories(test_core_layering PRIVATE ${CMAKE_SOURCE_DIR} ${RC_TESTS_DIR}
                           ${RANDOM123_INCLUDE})
add_dependencies(test_core_layering rc_core)
target_link_libraries(test_core_layering PRIVATE
  -Wl,--whole-archive $<TARGET_FILE:rc_core> -Wl,--no-whole-archive ${MATH_LIB} ${CMOCKA_LIB})
rc_test_no_lto(test_core_layering)
add_test(NAME core/layering COMMAND test_core_layering)
add_test(NAME core/layering_includes
  COMMAND sh -c "! grep -rnE '#include \"(params|batch|results|optimize|report|app)/' core/"
  WORKING_DIRECTORY ${CMAKE_SOURCE_DIR})
