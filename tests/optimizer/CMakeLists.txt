biomorph_add_test(optimizer_test
  SOURCES barrier_function_test.cc barrier_derivatives_test.cc barrier_solve_test.cc max_margin_phase_test.cc
          barrier_banded_test.cc barrier_metric_test.cc warm_start_test.cc
  LINK biomorph::controller_core
  LABELS unit)

# The force guarantee on the default hand's problem (models/hand3.xml through MuJoCo).
biomorph_add_test(optimizer_hand_guarantee_test
  SOURCES force_guarantee_test.cc
  LINK biomorph_controller
  LABELS unit)

# The optimizer sources compiled once more into a test with Eigen's run-time heap check and with
# assertions enabled (-UNDEBUG), so that any allocation inside Solve/Evaluate aborts the test.
biomorph_add_test(optimizer_no_alloc_test
  SOURCES barrier_no_alloc_test.cc
          ${BIOMORPH_SOURCE_ROOT}/controller/optimizer/barrier_optimizer.cc
          ${BIOMORPH_SOURCE_ROOT}/controller/optimizer/barrier_problem.cc
          ${BIOMORPH_SOURCE_ROOT}/controller/optimizer/max_margin_phase.cc
          ${BIOMORPH_SOURCE_ROOT}/controller/linalg/block_arrow_cholesky.cc
  LINK Eigen3::Eigen
  LABELS unit
  NO_PCH)
target_include_directories(optimizer_no_alloc_test PRIVATE ${BIOMORPH_SOURCE_ROOT})
target_compile_definitions(optimizer_no_alloc_test PRIVATE EIGEN_RUNTIME_NO_MALLOC)
target_compile_options(optimizer_no_alloc_test PRIVATE -UNDEBUG)
