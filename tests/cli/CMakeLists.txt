if(TARGET biomorph)
  find_package(nlohmann_json 3 REQUIRED)
  biomorph_add_test(cli_test SOURCES cli_test.cc LINK nlohmann_json::nlohmann_json LABELS cli)
  target_compile_definitions(cli_test PRIVATE BIOMORPH_CLI="$<TARGET_FILE:biomorph>")
  add_dependencies(cli_test biomorph)
endif()
# The options and outputs cli_test leaves out (free camera, video switches, --no-controller, a
# controlled run's summary and log columns, the plots); snapshots decoded with ffmpeg.
if(TARGET biomorph)
  biomorph_add_test(cli_options_test SOURCES cli_options_test.cc LINK nlohmann_json::nlohmann_json LABELS cli)
  target_compile_definitions(cli_options_test PRIVATE BIOMORPH_CLI="$<TARGET_FILE:biomorph>")
  add_dependencies(cli_options_test biomorph)
endif()
