find_package(GTest REQUIRED)
include(GoogleTest)

# Unit tests that take minutes under AddressSanitizer (long nonlinear reference simulations): labelled
# `unit_slow` (ctest -L takes a regular expression: -L unit still selects them), run in the main pass, left
# out of the sanitizer pass (ctest -L unit -LE slow). One label: gtest_discover_tests flattens a list.
set(FLEXLINK_SLOW_UNIT_TESTS test_truth_two_link test_geometric_stiffening test_force_position)

# The source tree's location, in one small object (support/paths.hpp): the test sources carry no absolute path,
# so ccache reuses their objects between clones.
add_library(flexlink_test_paths STATIC support/paths.cpp)
target_include_directories(flexlink_test_paths PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_definitions(flexlink_test_paths PRIVATE
  FLEXLINK_SOURCE_DIR="${PROJECT_SOURCE_DIR}" FLEXLINK_TEST_DATA_DIR="${CMAKE_CURRENT_SOURCE_DIR}")

# One GoogleTest executable per tested header, all linked to the library.
function(flexlink_add_gtest name)
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE flexlink::flexlink flexlink_test_paths GTest::gtest GTest::gtest_main)
  if(name MATCHES "^test_truth")
    target_link_libraries(${name} PRIVATE flexlink_truth)
  endif()
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_compile_options(${name} PRIVATE -Wall -Wextra -Wpedantic)
  if(name IN_LIST FLEXLINK_SLOW_UNIT_TESTS)
    gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES LABELS unit_slow)
  else()
    gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES LABELS unit)
    add_dependencies(unit_tests ${name})
  endif()
endfunction()

# `cmake --build B --target unit_tests` builds only what `ctest -L unit -LE slow` runs (the sanitizer pass).
add_custom_target(unit_tests)

file(GLOB unit_test_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/unit/test_*.cpp)
foreach(src ${unit_test_sources})
  get_filename_component(stem ${src} NAME_WE)
  flexlink_add_gtest(${stem} ${src})
endforeach()

if(FLEXLINK_BUILD_APPS AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/apps.cmake)
  include(${CMAKE_CURRENT_SOURCE_DIR}/apps.cmake)
endif()

# test_multilink compiles src/dynamics/multilink*.cpp a second time, into the test only, with EIGEN_RUNTIME_NO_MALLOC
# and Eigen's assertions on, so that Eigen::internal::set_is_malloc_allowed(false) really checks
# MultilinkPlant's evaluation (in the library, built with NDEBUG, the check would be a no-op). Its
# definitions take precedence over the static library's copy; the library itself is built unchanged.
if(TARGET test_multilink)
  target_sources(test_multilink PRIVATE ${PROJECT_SOURCE_DIR}/src/dynamics/multilink.cpp
                                        ${PROJECT_SOURCE_DIR}/src/dynamics/multilink_recursive.cpp)
  target_compile_definitions(test_multilink PRIVATE EIGEN_RUNTIME_NO_MALLOC)
  target_compile_options(test_multilink PRIVATE -UNDEBUG)
endif()

# A folder of GoogleTest sources outside the unit pass, one executable each, with its own label (and ctest properties).
function(flexlink_add_labelled_tests folder label)
  file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${folder}/test_*.cpp)
  foreach(src ${sources})
    get_filename_component(stem ${src} NAME_WE)
    add_executable(${stem} ${src})
    target_link_libraries(${stem} PRIVATE flexlink::flexlink flexlink_test_paths GTest::gtest GTest::gtest_main)
    if(stem MATCHES "^test_truth")  # the recordings are made on the truth plant in the test itself
      target_link_libraries(${stem} PRIVATE flexlink_truth)
    endif()
    target_include_directories(${stem} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
    target_compile_options(${stem} PRIVATE -Wall -Wextra -Wpedantic)
    gtest_discover_tests(${stem} DISCOVERY_TIMEOUT 60 PROPERTIES LABELS ${label} ${ARGN})
  endforeach()
endfunction()

# Diagnosis tests (label diag): slower, kept out of the sanitizer pass.
flexlink_add_labelled_tests(diag diag TIMEOUT 600)

# Tests on the real recordings of ../shared/data/real (label real): they skip, reported as skipped (gtest's
# "[  SKIPPED ]", which gtest_discover_tests maps to a skip), where that folder is absent.
flexlink_add_labelled_tests(real real)

# Includes run downward only (README "Architecture"): a script over every #include line of include/, src/, apps/
# and python/src/; the second test plants an upward include (model → io) and expects the script to name it, the
# third one of the truth plant (not installed) into the Python module.
find_package(Python3 REQUIRED COMPONENTS Interpreter)
add_test(NAME layering COMMAND Python3::Interpreter ${CMAKE_CURRENT_SOURCE_DIR}/layering/check_layers.py ${PROJECT_SOURCE_DIR})
add_test(NAME layering.detects_planted_include
         COMMAND Python3::Interpreter ${CMAKE_CURRENT_SOURCE_DIR}/layering/check_layers.py ${PROJECT_SOURCE_DIR}
                 --plant src/model/names.cpp:1:flexlink/io/csv.hpp)
add_test(NAME layering.python_does_not_include_the_truth_plant
         COMMAND Python3::Interpreter ${CMAKE_CURRENT_SOURCE_DIR}/layering/check_layers.py ${PROJECT_SOURCE_DIR}
                 --plant python/src/model.cpp:1:flexlink/truth/truth_plant.hpp)
set_tests_properties(layering.python_does_not_include_the_truth_plant PROPERTIES LABELS layering
  PASS_REGULAR_EXPRESSION "python/src/model.cpp:1: python includes truth .*\n.*1 upward include")
set_tests_properties(layering PROPERTIES LABELS layering)
set_tests_properties(layering.detects_planted_include PROPERTIES LABELS layering
  PASS_REGULAR_EXPRESSION "src/model/names.cpp:1: model includes io .*\n.*1 upward include")
