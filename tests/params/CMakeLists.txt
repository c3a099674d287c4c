# params: units, YAML loading, the parameter table and spreads (rc_test_files.h: temp files)
rc_add_test(params units rc_params)
rc_add_test(params yaml rc_params)
rc_add_test(params yaml_values rc_params)
rc_add_test(params yaml_keys rc_params)
rc_add_test(params yaml_file rc_params)
rc_add_test(params yaml_section rc_params)
rc_add_test(params params rc_params)
rc_add_test(params spread rc_params)
rc_add_test(params tune_spec rc_params)
rc_add_test(params compile rc_params)
rc_add_test(params check rc_params)
rc_add_test(params cycle rc_params)
# layering: params/ includes only core/ and itself
add_test(NAME params/layering_includes
  COMMAND sh -c "! grep -rnE '#include \"(batch|results|optimize|report|app)/' params/"
  WORKING_DIRECTORY ${CMAKE_SOURCE_DIR})
