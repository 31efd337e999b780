# models/: the default hand (models/hand3.xml) against its specification. The model is compiled by
# MuJoCo with the plugin library loaded at run time (mj_loadPluginLibrary), and its configuration
# read back with MuJoCo's mj_getPluginConfig: no adapter code is linked.
biomorph_add_test(models_hand3_test
  SOURCES hand3_test.cc
  LINK biomorph_core mujoco::mujoco
  LABELS unit)
target_compile_definitions(models_hand3_test PRIVATE BIOMORPH_PLUGIN_LIBRARY="$<TARGET_FILE:biomorph_plugin>")
add_dependencies(models_hand3_test biomorph_plugin)

# The hand with the plugins: the plugin's reader accepts it and finds the configured coordinates
# from the pose alone (unit); the passive hand hangs together (scenario).
biomorph_add_test(models_hand3_plugin_test
  SOURCES hand3_plugin_test.cc
  LINK biomorph_plugin
  LABELS unit)
biomorph_add_test(models_hand3_passive_test
  SOURCES hand3_passive_test.cc
  LINK biomorph_plugin
  LABELS scenario)

# The committed hand3.xml is the output of scripts/make_hand.py (the source of truth), and the
# parameter table of models/README.md is the script's --table.
find_program(BIOMORPH_PYTHON3 python3 PATHS /usr/bin NO_DEFAULT_PATH)
if(BIOMORPH_PYTHON3)
  add_test(NAME models.hand3_xml_is_generated
           COMMAND ${BIOMORPH_PYTHON3} ${BIOMORPH_SOURCE_ROOT}/scripts/make_hand.py
                   --check ${BIOMORPH_MODEL_DIR}/hand3.xml)
  add_test(NAME models.readme_table_is_generated
           COMMAND ${BIOMORPH_PYTHON3} ${BIOMORPH_SOURCE_ROOT}/scripts/make_hand.py
                   --check-readme ${BIOMORPH_MODEL_DIR}/README.md)
  set_tests_properties(models.hand3_xml_is_generated models.readme_table_is_generated
                       PROPERTIES LABELS unit)
endif()
