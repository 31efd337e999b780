biomorph_add_test(surfaces_test
  SOURCES surface_test_util.cc chart_test.cc geometry_test.cc project_test.cc factory_test.cc atlas_test.cc
          ellipsoid_atlas_test.cc geometry_memo_test.cc
  LINK biomorph_core
  LABELS unit)
