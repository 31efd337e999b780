# A project of a user's own that builds against an installed biomorph:
#   cmake -S tests/install/consumer -B /tmp/consumer -DCMAKE_PREFIX_PATH=<biomorph's install prefix>
cmake_minimum_required(VERSION 3.25)
project(biomorph_consumer LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 17)
find_package(biomorph 0.2 REQUIRED)
add_executable(hold_the_ball main.cc)
target_link_libraries(hold_the_ball PRIVATE biomorph::controller)
message(STATUS "biomorph ${biomorph_VERSION} built for MuJoCo ${biomorph_MUJOCO_VERSION}")
