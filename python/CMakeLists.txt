# The Python module `hjzones` (pybind11, numpy) and its pytest suite, run by ctest.
# Debian's interpreter, whose numpy, pytest and pybind11 scripts/install-deps.sh installs (not a
# pyenv or conda one earlier on PATH); -DPython3_EXECUTABLE=... chooses another.
if(NOT Python3_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python3_EXECUTABLE /usr/bin/python3)
endif()
find_package(Python3 REQUIRED COMPONENTS Interpreter Development)
find_package(pybind11 CONFIG REQUIRED)
# NO_EXTRAS: no link-time optimisation (its serial LTRANS warning) and no stripping.
pybind11_add_module(hjzones_python NO_EXTRAS hjzones_module.cpp scene_bindings.cpp
                     verification_bindings.cpp)
set_target_properties(hjzones_python PROPERTIES OUTPUT_NAME hjzones)
target_link_libraries(hjzones_python PRIVATE hjzones)
# The install component `python`: under scikit-build-core (`pip install .`, pyproject.toml) the
# wheel's root, which becomes site-packages; else `cmake --install build --component python
# --prefix VENV` puts the module into VENV/lib/pythonX.Y/site-packages.
if(SKBUILD)
  set(HJZONES_PYTHON_DESTINATION .)
else()
  set(HJZONES_PYTHON_DESTINATION
      lib/python${Python3_VERSION_MAJOR}.${Python3_VERSION_MINOR}/site-packages)
endif()
install(TARGETS hjzones_python LIBRARY DESTINATION ${HJZONES_PYTHON_DESTINATION} COMPONENT python)

if(HJZONES_BUILD_TESTS)
  add_test(NAME python_api COMMAND ${Python3_EXECUTABLE} -m pytest -q -p no:cacheprovider
    ${CMAKE_CURRENT_SOURCE_DIR}/tests)
  set_tests_properties(python_api PROPERTIES ENVIRONMENT
    "PYTHONPATH=$<TARGET_FILE_DIR:hjzones_python>;HJZONES_CLI=$<TARGET_FILE:hjzones_cli>")
endif()
