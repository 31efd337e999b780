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

# The committed models are the generator's output (python -m biomorph.make_hand, the source of
# truth: python/biomorph/make_hand.py) and the parameter table of models/README.md is its --table;
# the gallery's models hold what their variants say, pass `biomorph analyze` and a short closed loop.
if(TARGET biomorph_python AND TARGET biomorph)
  set(generator ${BIOMORPH_PYTHON} -m biomorph.make_hand)
  add_test(NAME models.hand3_xml_is_generated COMMAND ${generator} --check ${BIOMORPH_MODEL_DIR}/hand3.xml)
  add_test(NAME models.readme_table_is_generated COMMAND ${generator} --check-readme ${BIOMORPH_MODEL_DIR}/README.md)
  add_test(NAME models.gallery_is_generated COMMAND ${generator} --check-gallery ${BIOMORPH_MODEL_DIR}/gallery)
  add_test(NAME models.gallery
           COMMAND ${BIOMORPH_PYTHON} -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}/test_gallery.py
           WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
  set(generated models.hand3_xml_is_generated models.readme_table_is_generated models.gallery_is_generated)
  set_tests_properties(${generated} models.gallery PROPERTIES
                       ENVIRONMENT "PYTHONPATH=${CMAKE_BINARY_DIR}/python;BIOMORPH_MODEL_DIR=${BIOMORPH_MODEL_DIR};BIOMORPH_CLI=$<TARGET_FILE:biomorph>")
  set_tests_properties(${generated} PROPERTIES LABELS unit)
  set_tests_properties(models.gallery PROPERTIES LABELS scenario TIMEOUT 600)
endif()
