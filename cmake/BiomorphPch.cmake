# Precompiled headers: parsing Eigen (and, for tests, GoogleTest and MuJoCo) is most of a
# translation unit's compile time here, so every library and every test reuses one precompiled
# copy. Two owners, because a precompiled header is only valid for the flags it was made with:
# libraries are compiled position-independent (-fPIC), test executables -fPIE.
#   biomorph_use_library_pch(<target>)   Eigen and the standard library (no MuJoCo: the core stays
#                                        free of it even through a precompiled header)
#   tests use biomorph_test_pch through biomorph_add_test (tests/CMakeLists.txt)
add_library(biomorph_library_pch OBJECT ${CMAKE_CURRENT_LIST_DIR}/pch.cc)
target_link_libraries(biomorph_library_pch PUBLIC Eigen3::Eigen)
target_precompile_headers(biomorph_library_pch PRIVATE <Eigen/Dense> <Eigen/Geometry> <algorithm> <cmath>
                          <memory> <string> <vector>)

function(biomorph_use_library_pch target)
  target_precompile_headers(${target} REUSE_FROM biomorph_library_pch)
endfunction()
