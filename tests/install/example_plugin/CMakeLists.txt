# A plugin built outside the stereobench tree, against an installed stereobench: what a user's
# own plugin project looks like. .ci/install-check.sh builds it against a fresh install:
#   cmake -S tests/install/example_plugin -B /tmp/b -DCMAKE_PREFIX_PATH=PREFIX
#   cmake --build /tmp/b
# then lists and runs it with PREFIX/bin/stereobench --plugin-path /tmp/b.
# (Not part of the tree's build: tests/install/ has no CMakeLists.txt.)
cmake_minimum_required(VERSION 3.22)
project(stereobench_example_plugin LANGUAGES CXX)

find_package(stereobench 0.1 REQUIRED)

# OpenCV imgproc comes with stereobench::core; a plugin names any other library in LIBS.
stereobench_add_plugin(sb_detector_example_harris SOURCES example_harris.cc)
