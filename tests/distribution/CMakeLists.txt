biomorph_add_test(distribution_test
  SOURCES force_distribution_test.cc orthonormal_basis_test.cc banded_basis_test.cc
  LINK biomorph_controller_core
  LABELS unit)
biomorph_add_test(distribution_no_allocation_test
  SOURCES no_allocation_test.cc
  LINK biomorph_controller_core
  LABELS unit)
