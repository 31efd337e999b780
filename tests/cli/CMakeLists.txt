if(TARGET biomorph)
  find_package(nlohmann_json 3 REQUIRED)
  biomorph_add_test(cli_test SOURCES cli_test.cc LINK nlohmann_json::nlohmann_json LABELS cli)
  target_compile_definitions(cli_test PRIVATE BIOMORPH_CLI="$<TARGET_FILE:biomorph>")
  add_dependencies(cli_test biomorph)
  biomorph_add_test(cli_hostile_input_test SOURCES hostile_input_test.cc LABELS cli asan)
  target_compile_definitions(cli_hostile_input_test PRIVATE BIOMORPH_CLI="$<TARGET_FILE:biomorph>")
  add_dependencies(cli_hostile_input_test biomorph)
endif()
# The options and outputs cli_test leaves out (free camera, video switches, --no-controller, a
# controlled run's summary and log columns, the plots); snapshots decoded with ffmpeg.
if(TARGET biomorph)
  biomorph_add_test(cli_options_test SOURCES cli_options_test.cc LINK nlohmann_json::nlohmann_json LABELS cli)
  target_compile_definitions(cli_options_test PRIVATE BIOMORPH_CLI="$<TARGET_FILE:biomorph>")
  add_dependencies(cli_options_test biomorph)
endif()
# The verdicts of simulate and analyze (each failure kind, exit codes, summary.json against the
# run's own log), --set, and the short-run and --log-every edges.
if(TARGET biomorph)
  biomorph_add_test(cli_verdict_test SOURCES verdict_test.cc LINK nlohmann_json::nlohmann_json LABELS cli)
  target_compile_definitions(cli_verdict_test PRIVATE BIOMORPH_CLI="$<TARGET_FILE:biomorph>")
  add_dependencies(cli_verdict_test biomorph)
endif()
