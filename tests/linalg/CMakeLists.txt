biomorph_add_test(linalg_test
  SOURCES axpy_test.cc block_diagonal_lu_test.cc block_arrow_cholesky_test.cc
  LINK biomorph_controller_core
  LABELS unit)
