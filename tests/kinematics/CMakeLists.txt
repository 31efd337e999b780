# Contact kinematics (Montana's equations): closed forms, statuses, and the rolling / sliding
# invariant that settles the sign and frame conventions.
add_library(biomorph_kinematics_test_harness STATIC contact_motion_harness.cc)
biomorph_target_includes(biomorph_kinematics_test_harness)
target_link_libraries(biomorph_kinematics_test_harness PUBLIC biomorph_core)

biomorph_add_test(kinematics_montana_test SOURCES montana_test.cc
                  LINK biomorph_kinematics_test_harness LABELS unit)
biomorph_add_test(kinematics_rolling_invariant_test SOURCES rolling_invariant_test.cc
                  LINK biomorph_kinematics_test_harness LABELS unit)
biomorph_add_test(kinematics_relative_twist_test SOURCES relative_twist_test.cc
                  LINK biomorph_core LABELS unit)
biomorph_add_test(kinematics_montana_memo_test SOURCES montana_memo_test.cc
                  LINK biomorph_core LABELS unit)
