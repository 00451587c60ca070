# A controller outside the s2c tree that embeds the deployed safety filter:
# built against an installed s2c (cmake --install, or the s2c-dev package).
#
#   cmake -S examples/embed_filter -B build-embed -DCMAKE_PREFIX_PATH=/path/to/prefix
#   cmake --build build-embed
#   build-embed/embed_filter DEPLOY_DIR [ROBOT] < observation-and-action.txt
cmake_minimum_required(VERSION 3.25)
project(embed_filter LANGUAGES CXX)

find_package(s2c 0.1 REQUIRED)

add_executable(embed_filter main.cpp)
# s2c::filter brings its include root (include/s2c), C++20, s2c::nn,
# s2c::base and their dependencies (Eigen, yaml-cpp, OpenSSL).
target_link_libraries(embed_filter PRIVATE s2c::filter)
