# bench_plugin: mj_step time of MuJoCo alone (the model without its <extension>) and with the
# plugins, side by side, for a model with the three-finger hand's counts (models/hand3.xml, or a
# generated one).
add_executable(bench_plugin plugin_step_bench.cc)
target_link_libraries(bench_plugin PRIVATE biomorph::plugin benchmark::benchmark)
target_compile_definitions(bench_plugin PRIVATE BIOMORPH_MODEL_DIR="${BIOMORPH_MODEL_DIR}")

# bench_implicit_system: the springs' implicit system alone (MuJoCo-free) on the default hand's
# block pattern: assembly, factorization, solve.
add_executable(bench_implicit_system implicit_system_bench.cc)
target_link_libraries(bench_implicit_system PRIVATE biomorph_core benchmark::benchmark)

# rolling_valley_sweep: the preloaded contact's rolling mode across timesteps under one contact
# stiffness and integration form (plugin/README.md, "Integration"; the scene of
# tests/plugin/rolling_valley_edge_test.cc).
find_package(CLI11 REQUIRED)
add_executable(rolling_valley_sweep rolling_valley_sweep.cc)
target_link_libraries(rolling_valley_sweep PRIVATE biomorph::plugin CLI11::CLI11)
