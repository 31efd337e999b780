biomorph_add_test(se3_test SOURCES se3_test.cc LINK biomorph_core LABELS unit)
biomorph_add_test(virtual_chain_test SOURCES virtual_chain_test.cc LINK biomorph_core LABELS unit)
biomorph_add_test(double2_test SOURCES double2_test.cc LINK biomorph_core LABELS unit)
