cmake_minimum_required(VERSION 3.20)
project(flexlink VERSION 0.1.0 LANGUAGES CXX)

# ---- options (project-prefixed so flexlink can be a subproject) ----------------------------------
option(FLEXLINK_BUILD_APPS "Build the command-line apps (flexsim, flexmodes)" ON)
option(FLEXLINK_BUILD_TESTS "Build the GoogleTest suite" ON)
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

if(FLEXLINK_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

# ---- the library ---------------------------------------------------------------------------------
configure_file(cmake/version.hpp.in ${CMAKE_CURRENT_BINARY_DIR}/include/flexlink/version.hpp @ONLY)

file(GLOB_RECURSE FLEXLINK_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(flexlink ${FLEXLINK_SOURCES})
add_library(flexlink::flexlink ALIAS flexlink)
if(FLEXLINK_UNITY_BUILD)
  # Fixed groups, one per layer (a source in no group is compiled on its own): batches that shift whenever a
  # file is added would put unrelated files' internal names side by side. multilink.cpp stays alone —
  # test_multilink links its own allocation-checked copy over the library's, which must be an object of its own.
  set_target_properties(flexlink PROPERTIES UNITY_BUILD ON UNITY_BUILD_MODE GROUP)
  set(FLEXLINK_UNITY_GROUPS
    "modes:beam_modes fem_modes lumped_modes make_basis modal_integrals polynomial_modes quadrature names"
    "dynamics:linear_link linearize one_link transfer"
    "traj:bernstein flat_output frequency_inversion input_shaping optimal_planner wiener_feedforward"
    "sim_io:simulate input_signal csv scenario tables summary planner"
    "ident:diagnosis diagnosis_locate effects recording replay_problem linear_replay report"
    "truth:truth_plant truth_two_link")
  foreach(entry ${FLEXLINK_UNITY_GROUPS})
    string(REPLACE ":" ";" parts "${entry}")
    list(GET parts 0 group)
    list(GET parts 1 stems)
    string(REPLACE " " ";" stems "${stems}")
    foreach(stem ${stems})
      set_source_files_properties(src/${stem}.cpp PROPERTIES UNITY_GROUP ${group})
    endforeach()
  endforeach()
endif()
target_compile_features(flexlink PUBLIC cxx_std_17)
target_compile_options(flexlink PRIVATE -Wall -Wextra -Wpedantic)
target_include_directories(flexlink PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<BUILD_INTERFACE:${CMAKE_CURRENT_BINARY_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(flexlink
  PUBLIC Eigen3::Eigen
  PRIVATE SUNDIALS::cvode_shared SUNDIALS::ida_shared SUNDIALS::nvecserial_shared
          SUNDIALS::sunlinsoldense_shared SUNDIALS::sunmatrixdense_shared
          SUNDIALS::sunnonlinsolfixedpoint_shared
          yaml-cpp NLopt::nlopt Ipopt::Ipopt Threads::Threads)
set_target_properties(flexlink PROPERTIES VERSION ${PROJECT_VERSION} SOVERSION ${PROJECT_VERSION_MAJOR}
                                          EXPORT_NAME flexlink)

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
install(DIRECTORY include/flexlink DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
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
