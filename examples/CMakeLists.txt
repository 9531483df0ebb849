# The examples, built as a user's project against the installed flexlink (find_package), as CI does:
#   cmake -S examples -B build-examples -DCMAKE_PREFIX_PATH=<prefix> && cmake --build build-examples
cmake_minimum_required(VERSION 3.20)
project(flexlink_examples LANGUAGES CXX)
find_package(flexlink 0.1 REQUIRED)
# the scenarios and recordings the examples read (data/ of the source tree)
set(FLEXLINK_EXAMPLE_DATA "${CMAKE_CURRENT_SOURCE_DIR}/../data" CACHE PATH "flexlink's data/ folder")
file(GLOB examples CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/[0-9][0-9]_*.cpp)
foreach(src ${examples})
  get_filename_component(stem ${src} NAME_WE)
  add_executable(example_${stem} ${src})
  target_link_libraries(example_${stem} PRIVATE flexlink::flexlink)
  target_compile_definitions(example_${stem} PRIVATE FLEXLINK_EXAMPLE_DATA="${FLEXLINK_EXAMPLE_DATA}")
endforeach()
