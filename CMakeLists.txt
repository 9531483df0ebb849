cmake_minimum_required(VERSION 3.20)
project(flexlink VERSION 0.1.0 LANGUAGES CXX)

# ---- options (project-prefixed so flexlink can be a subproject) ----------------------------------
option(FLEXLINK_BUILD_APPS "Build the command-line apps (flexsim, flexmodes)" ON)
option(FLEXLINK_BUILD_TESTS "Build the GoogleTest suite" ON)
option(FLEXLINK_BUILD_PYTHON "Build the Python module flexlink (nanobind; python/)" OFF)
option(FLEXLINK_BUILD_BENCHMARKS "Build the Google Benchmark programs under tests/bench" OFF)
option(FLEXLINK_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
# A few large translation units instead of one per source: Eigen's templates are instantiated and optimised
# once per batch rather than once per file (a fresh build of the library in about half the time). The scripts
# turn it on; a plain configure keeps one unit per file, so a missing include still shows.
option(FLEXLINK_UNITY_BUILD "Compile the library's sources in unity batches" OFF)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE RelWithDebInfo CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
list(APPEND CMAKE_MODULE_PATH "${CMAKE_CURRENT_SOURCE_DIR}/cmake")

include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

# ---- dependencies: Debian 12 packages only, nothing is downloaded -------------------------------
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(SUNDIALS 6.4 REQUIRED)
find_package(yaml-cpp REQUIRED)
find_package(NLopt REQUIRED)
find_package(Ipopt REQUIRED)   # cmake/FindIpopt.cmake (Ipopt 3.11 ships only pkg-config)
find_package(Threads REQUIRED) # the diagnosis fits candidates in parallel
find_package(LAPACK REQUIRED)  # dgees: the ordered Schur form of the LQR's Riccati solver (control/lqr.hpp)

if(FLEXLINK_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

# ---- the library ---------------------------------------------------------------------------------
configure_file(cmake/version.hpp.in ${CMAKE_CURRENT_BINARY_DIR}/include/flexlink/version.hpp @ONLY)

# src/ mirrors include/flexlink/ folder for folder; src/truth/ is the separate flexlink_truth target below.
file(GLOB_RECURSE FLEXLINK_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
set(FLEXLINK_TRUTH_SOURCES ${FLEXLINK_SOURCES})
list(FILTER FLEXLINK_SOURCES EXCLUDE REGEX "/src/truth/")
list(FILTER FLEXLINK_TRUTH_SOURCES INCLUDE REGEX "/src/truth/")
add_library(flexlink ${FLEXLINK_SOURCES})
add_library(flexlink::flexlink ALIAS flexlink)
if(FLEXLINK_UNITY_BUILD)
  # One unity group per layer folder of src/ (a source outside the folders is compiled on its own): batches
  # that shift whenever a file is added would put unrelated files' internal names side by side.
  # dynamics/multilink.cpp and multilink_recursive.cpp stay alone — test_multilink links its own
  # allocation-checked copies over the library's, which must be objects of their own.
  set_target_properties(flexlink PROPERTIES UNITY_BUILD ON UNITY_BUILD_MODE GROUP)
  foreach(source ${FLEXLINK_SOURCES})
    file(RELATIVE_PATH rel ${CMAKE_CURRENT_SOURCE_DIR}/src ${source})
    get_filename_component(folder ${rel} DIRECTORY)
    if(folder AND NOT rel MATCHES "^dynamics/multilink(_recursive)?\\.cpp$")
      set_source_files_properties(${source} PROPERTIES UNITY_GROUP ${folder})
    endif()
  endforeach()
endif()
target_compile_features(flexlink PUBLIC cxx_std_17)
target_compile_options(flexlink PRIVATE -Wall -Wextra -Wpedantic)
target_include_directories(flexlink PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)  # "detail/…", "ident/detail/…"
target_include_directories(flexlink PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<BUILD_INTERFACE:${CMAKE_CURRENT_BINARY_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(flexlink
  PUBLIC Eigen3::Eigen
  PRIVATE SUNDIALS::cvode_shared SUNDIALS::ida_shared SUNDIALS::nvecserial_shared
          SUNDIALS::sunlinsoldense_shared SUNDIALS::sunmatrixdense_shared
          SUNDIALS::sunnonlinsolfixedpoint_shared
          yaml-cpp NLopt::nlopt Ipopt::Ipopt Threads::Threads LAPACK::LAPACK)
set_target_properties(flexlink PROPERTIES VERSION ${PROJECT_VERSION} SOVERSION ${PROJECT_VERSION_MAJOR}
                                          EXPORT_NAME flexlink)

# ---- the truth plants: their own target, linked by flexrecord, the tests and the benchmarks only ---------------
# Independent plant physics (its own elements) that shares with the library only the controller, the scenario
# and recording types, parsing and formatting; neither installed nor exported.
add_library(flexlink_truth STATIC ${FLEXLINK_TRUTH_SOURCES})
if(FLEXLINK_UNITY_BUILD)
  set_target_properties(flexlink_truth PROPERTIES UNITY_BUILD ON UNITY_BUILD_MODE GROUP)
  set_source_files_properties(${FLEXLINK_TRUTH_SOURCES} PROPERTIES UNITY_GROUP truth)
endif()
target_compile_options(flexlink_truth PRIVATE -Wall -Wextra -Wpedantic)
target_include_directories(flexlink_truth PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(flexlink_truth
  PUBLIC flexlink
  PRIVATE SUNDIALS::cvode_shared SUNDIALS::nvecserial_shared SUNDIALS::sunmatrixdense_shared)

# ---- apps ----------------------------------------------------------------------------------------
if(FLEXLINK_BUILD_APPS)
  add_subdirectory(apps)
endif()

# ---- install and export a CMake package ----------------------------------------------------------
set(FLEXLINK_CONFIGDIR ${CMAKE_INSTALL_LIBDIR}/cmake/flexlink)
install(TARGETS flexlink EXPORT flexlink-targets
        LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
        RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(DIRECTORY include/flexlink DESTINATION ${CMAKE_INSTALL_INCLUDEDIR} PATTERN truth EXCLUDE)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/include/flexlink/version.hpp
        DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/flexlink)
install(EXPORT flexlink-targets NAMESPACE flexlink:: DESTINATION ${FLEXLINK_CONFIGDIR})
configure_package_config_file(cmake/flexlink-config.cmake.in
  ${CMAKE_CURRENT_BINARY_DIR}/flexlink-config.cmake INSTALL_DESTINATION ${FLEXLINK_CONFIGDIR})
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/flexlink-config-version.cmake
  COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/flexlink-config.cmake
              ${CMAKE_CURRENT_BINARY_DIR}/flexlink-config-version.cmake
              cmake/FindIpopt.cmake
        DESTINATION ${FLEXLINK_CONFIGDIR})

# ---- tests and benchmarks ------------------------------------------------------------------------
if(FLEXLINK_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(FLEXLINK_BUILD_BENCHMARKS)
  add_subdirectory(tests/bench)
endif()

# ---- Python bindings ------------------------------------------------------------------------------
if(FLEXLINK_BUILD_PYTHON)
  add_subdirectory(python)
endif()
