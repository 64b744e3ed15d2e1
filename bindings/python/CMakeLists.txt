# The Python package `sightline`: the pybind11 extension `_sightline` plus pure-Python helpers, laid
# out in ${CMAKE_BINARY_DIR}/python/sightline so that PYTHONPATH=<build>/python imports it in place.

# Debian's /usr/bin/python3 has numpy and cv2 (the top-level cache default); see CONTRIBUTING.md ("Build").
find_package(Python3 REQUIRED COMPONENTS Interpreter Development.Module NumPy)
set(PYBIND11_FINDPYTHON ON)
find_package(pybind11 CONFIG REQUIRED)

# Where `cmake --install` puts the package directory `sightline/` (relative to the prefix, or absolute).
# Debian's interpreter searches <prefix>/lib/python3/dist-packages (not the multiarch libdir).
set(SIGHTLINE_PYTHON_INSTALL_DIR "lib/python3/dist-packages"
    CACHE PATH "Directory that receives the installed Python package 'sightline'")

set(SIGHTLINE_PYTHON_PACKAGE_DIR ${CMAKE_BINARY_DIR}/python/sightline)

pybind11_add_module(sightline_python MODULE
  src/module.cpp
  src/convert.cpp
  src/bind_backend.cpp
  src/bind_harris.cpp
  src/bind_tracking.cpp
  src/bind_geometry.cpp
  src/bind_mapping.cpp
  src/bind_guidance.cpp
  src/bind_sim.cpp
  src/bind_replay.cpp src/bind_pipeline.cpp src/bind_cli.cpp)
target_link_libraries(sightline_python PRIVATE sightline::sightline sightline_sim sightline_cli_commands)
target_include_directories(sightline_python PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_compile_definitions(sightline_python PRIVATE SIGHTLINE_VERSION="${PROJECT_VERSION}")

# The installed module finds libsightline relative to itself; the build tree gets CMake's usual
# absolute build RPATH to core/.
if(IS_ABSOLUTE "${SIGHTLINE_PYTHON_INSTALL_DIR}")
  set(_sightline_py_full "${SIGHTLINE_PYTHON_INSTALL_DIR}/sightline")
else()
  set(_sightline_py_full "${CMAKE_INSTALL_PREFIX}/${SIGHTLINE_PYTHON_INSTALL_DIR}/sightline")
endif()
file(RELATIVE_PATH _sightline_py_to_lib "${_sightline_py_full}" "${CMAKE_INSTALL_FULL_LIBDIR}")
set_target_properties(sightline_python PROPERTIES
  OUTPUT_NAME _sightline
  LIBRARY_OUTPUT_DIRECTORY ${SIGHTLINE_PYTHON_PACKAGE_DIR}
  INSTALL_RPATH "$ORIGIN/${_sightline_py_to_lib}")

# The pure-Python part, copied on every build so that edits are picked up.
set(SIGHTLINE_PYTHON_FILES __init__.py __main__.py cv2compat.py figures.py pipeline.py replay.py _atomic.py simulate.py
  __init__.pyi py.typed campaign/__init__.py campaign/spec.py campaign/runs.py campaign/results.py campaign/runner.py
  campaign/figures.py)
set(_sightline_py_copies)
foreach(file IN LISTS SIGHTLINE_PYTHON_FILES)
  get_filename_component(_folder ${file} DIRECTORY)
  add_custom_command(
    OUTPUT ${SIGHTLINE_PYTHON_PACKAGE_DIR}/${file}
    COMMAND ${CMAKE_COMMAND} -E make_directory ${SIGHTLINE_PYTHON_PACKAGE_DIR}/${_folder}
    COMMAND ${CMAKE_COMMAND} -E copy_if_different ${CMAKE_CURRENT_SOURCE_DIR}/sightline/${file}
            ${SIGHTLINE_PYTHON_PACKAGE_DIR}/${file}
    DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/sightline/${file}
    COMMENT "Copying sightline/${file} into the build tree"
    VERBATIM)
  list(APPEND _sightline_py_copies ${SIGHTLINE_PYTHON_PACKAGE_DIR}/${file})
endforeach()
add_custom_target(sightline_python_files ALL DEPENDS ${_sightline_py_copies})
add_dependencies(sightline_python sightline_python_files)

install(TARGETS sightline_python
  LIBRARY DESTINATION ${SIGHTLINE_PYTHON_INSTALL_DIR}/sightline COMPONENT python)
foreach(file IN LISTS SIGHTLINE_PYTHON_FILES)
  get_filename_component(_folder ${file} DIRECTORY)
  install(FILES ${CMAKE_CURRENT_SOURCE_DIR}/sightline/${file}
    DESTINATION ${SIGHTLINE_PYTHON_INSTALL_DIR}/sightline/${_folder} COMPONENT python)
endforeach()
