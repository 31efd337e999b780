# The command-line program `biomorph` (simulate, analyze, sweep).
find_package(CLI11 REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
file(GLOB BIOMORPH_CLI_SOURCES CONFIGURE_DEPENDS *.cc)
add_executable(biomorph ${BIOMORPH_CLI_SOURCES})
target_link_libraries(biomorph PRIVATE biomorph_controller biomorph_render CLI11::CLI11 nlohmann_json::nlohmann_json)
target_include_directories(biomorph PRIVATE ${BIOMORPH_SOURCE_ROOT})
# The plots are drawn by scripts/plot_log.py with the project environment's Python (matplotlib).
target_compile_definitions(biomorph PRIVATE
  BIOMORPH_VERSION="${PROJECT_VERSION}"
  BIOMORPH_PYTHON_FOR_PLOTS="${BIOMORPH_PYTHON}"
  BIOMORPH_BUILD_PYTHON_DIR="${CMAKE_BINARY_DIR}/python"
  BIOMORPH_SOURCE_SCRIPTS_DIR="${BIOMORPH_SOURCE_ROOT}/scripts"
  BIOMORPH_INSTALLED_SCRIPTS_DIR="${CMAKE_INSTALL_FULL_DATADIR}/biomorph/scripts")
install(TARGETS biomorph RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(FILES ${BIOMORPH_SOURCE_ROOT}/scripts/plot_log.py DESTINATION ${CMAKE_INSTALL_DATADIR}/biomorph/scripts)
