# bench_controller: one whole control update of the default hand, and the closed-loop real-time
# factor with physics and control at their default rates.
add_executable(bench_controller control_bench.cc)
target_link_libraries(bench_controller PRIVATE biomorph::controller benchmark::benchmark)
target_compile_definitions(bench_controller PRIVATE BIOMORPH_MODEL_DIR="${BIOMORPH_MODEL_DIR}")
