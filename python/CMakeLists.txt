# The Python module flexlink._flexlink (nanobind) and the package around it (python/flexlink/*.py).
# Built by the main build with -DFLEXLINK_BUILD_PYTHON=ON (scripts/setup.sh: its tests run in ctest, label
# `python`) and by `pip install .` (pyproject.toml, scikit-build-core: only the `python` install component).
find_package(Python 3.8 REQUIRED COMPONENTS Interpreter Development.Module)
if(NOT nanobind_ROOT)
  execute_process(COMMAND "${Python_EXECUTABLE}" -m nanobind --cmake_dir
                  OUTPUT_VARIABLE nanobind_ROOT OUTPUT_STRIP_TRAILING_WHITESPACE RESULT_VARIABLE nanobind_found)
  if(NOT nanobind_found EQUAL 0)
    message(FATAL_ERROR "FLEXLINK_BUILD_PYTHON: ${Python_EXECUTABLE} has no nanobind (pip install nanobind)")
  endif()
endif()
find_package(nanobind CONFIG REQUIRED)

nanobind_add_module(_flexlink NB_STATIC
  src/module.cpp src/simulation.cpp src/model.cpp src/diagnosis.cpp)
target_link_libraries(_flexlink PRIVATE flexlink)
target_compile_options(_flexlink PRIVATE -Wall -Wextra)

# The package in the build tree, as pip installs it: build/python/flexlink/{__init__.py, …, _flexlink*.so}, so
# that PYTHONPATH=build/python imports the module just built.
set(FLEXLINK_PY_PACKAGE ${CMAKE_CURRENT_BINARY_DIR}/flexlink)
set_target_properties(_flexlink PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${FLEXLINK_PY_PACKAGE})
file(GLOB FLEXLINK_PY_FILES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/flexlink/*.py)
set(copied)
foreach(f ${FLEXLINK_PY_FILES})
  get_filename_component(n ${f} NAME)
  add_custom_command(OUTPUT ${FLEXLINK_PY_PACKAGE}/${n} COMMAND ${CMAKE_COMMAND} -E copy ${f} ${FLEXLINK_PY_PACKAGE}/${n}
                     DEPENDS ${f} VERBATIM)
  list(APPEND copied ${FLEXLINK_PY_PACKAGE}/${n})
endforeach()
add_custom_target(flexlink_python_package ALL DEPENDS ${copied})
add_dependencies(_flexlink flexlink_python_package)

install(TARGETS _flexlink LIBRARY DESTINATION flexlink COMPONENT python)

if(FLEXLINK_BUILD_TESTS AND FLEXLINK_BUILD_APPS)
  # One ctest per pytest file; they compare with the apps' CSVs (FLEXSIM, FLEXDIAG) and run from the source tree.
  file(GLOB FLEXLINK_PY_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/tests/test_*.py)
  foreach(t ${FLEXLINK_PY_TESTS})
    get_filename_component(n ${t} NAME_WE)
    add_test(NAME python.${n} COMMAND ${Python_EXECUTABLE} -m pytest -q -p no:cacheprovider ${t}
             WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
    set_tests_properties(python.${n} PROPERTIES LABELS python
      ENVIRONMENT "PYTHONPATH=${CMAKE_CURRENT_BINARY_DIR};FLEXSIM=$<TARGET_FILE:flexsim>;FLEXTRAJ=$<TARGET_FILE:flextraj>;FLEXDIAG=$<TARGET_FILE:flexdiag>;FLEXLINK_ROOT=${PROJECT_SOURCE_DIR}")
  endforeach()
endif()
