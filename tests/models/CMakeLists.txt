# models/: the default hand (models/hand3.xml) against its specification (issue 4).
biomorph_add_test(models_hand3_test
  SOURCES hand3_test.cc
  LINK biomorph_core mujoco::mujoco
  LABELS unit)

# The hand with the plugin attached: the plugin's reader accepts it and finds the configured
# coordinates from the pose alone (unit); the passive hand hangs together (scenario).
if(TARGET biomorph_plugin)
  biomorph_add_test(models_hand3_plugin_test
    SOURCES hand3_plugin_test.cc
    LINK biomorph_plugin
    LABELS unit)
  biomorph_add_test(models_hand3_passive_test
    SOURCES hand3_passive_test.cc
    LINK biomorph_plugin
    LABELS scenario)
endif()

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
