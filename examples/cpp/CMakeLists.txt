# A program of a user's own project, built against an installed satstereo:
#   cmake -S examples/cpp -B build-example -DCMAKE_PREFIX_PATH=/where/satstereo/is/installed
cmake_minimum_required(VERSION 3.22)
project(SatStereoExample LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 20)
find_package(SatStereo REQUIRED)
add_executable(match_pair match_pair.cc)
target_link_libraries(match_pair PRIVATE satstereo::io satstereo::sgm satstereo::eval)
