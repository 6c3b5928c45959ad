# The Python module gerosim (pybind11 over the libraries; docs/python.md). Built for Debian's
# interpreter (/usr/bin/python3, whose numpy and pytest come from Debian packages) unless
# Python_EXECUTABLE names another. In the build tree the package is build/python/gerosim
# (tests/python runs on it with PYTHONPATH=build/python); cmake --install puts it into the
# interpreter's site folder under the install prefix (GEROSIM_PYTHON_INSTALL_DIR).
if(NOT DEFINED Python_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python_EXECUTABLE /usr/bin/python3)
endif()
find_package(Python 3.9 COMPONENTS Interpreter Development.Module QUIET)
set(PYBIND11_FINDPYTHON ON)
find_package(pybind11 2.6 CONFIG QUIET)
if(NOT Python_FOUND OR NOT pybind11_FOUND)
  message(STATUS "gerosim: no Python module (needs python3-dev and pybind11-dev; scripts/install-deps.sh)")
  return()
endif()
message(STATUS "gerosim: Python module for ${Python_EXECUTABLE} (${Python_VERSION})")
set(GEROSIM_PYTHON_FOUND ON PARENT_SCOPE)
set(GEROSIM_PYTHON_EXECUTABLE ${Python_EXECUTABLE} PARENT_SCOPE)

pybind11_add_module(gerosim_python src/module.cpp)
set_target_properties(gerosim_python PROPERTIES OUTPUT_NAME _gerosim
                      LIBRARY_OUTPUT_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}/gerosim)
target_link_libraries(gerosim_python PRIVATE gerosim::geometry gerosim::solver gerosim::table gerosim::core fmt::fmt)
# The pure-Python part beside the extension, so that the build tree is an importable package.
configure_file(gerosim/__init__.py ${CMAKE_CURRENT_BINARY_DIR}/gerosim/__init__.py COPYONLY)
# The interpreter it is built for, for the import error another interpreter gets.
configure_file(gerosim/_build.py.in ${CMAKE_CURRENT_BINARY_DIR}/gerosim/_build.py @ONLY)

# Debian's interpreters read <prefix>/lib/python3.X/dist-packages; others site-packages.
execute_process(COMMAND ${Python_EXECUTABLE} -c
                  "import sysconfig; print('dist-packages' if 'deb_system' in sysconfig.get_scheme_names() else 'site-packages')"
                OUTPUT_VARIABLE gerosim_site_folder OUTPUT_STRIP_TRAILING_WHITESPACE)
set(GEROSIM_PYTHON_INSTALL_DIR "lib/python${Python_VERSION_MAJOR}.${Python_VERSION_MINOR}/${gerosim_site_folder}"
    CACHE STRING "where cmake --install puts the gerosim Python package (relative to the prefix)")
install(TARGETS gerosim_python LIBRARY DESTINATION ${GEROSIM_PYTHON_INSTALL_DIR}/gerosim)
install(FILES gerosim/__init__.py ${CMAKE_CURRENT_BINARY_DIR}/gerosim/_build.py DESTINATION ${GEROSIM_PYTHON_INSTALL_DIR}/gerosim)
# Say where it went and whether the interpreter finds it there without PYTHONPATH.
install(CODE "
  set(site \"\${CMAKE_INSTALL_PREFIX}/${GEROSIM_PYTHON_INSTALL_DIR}\")
  execute_process(COMMAND ${Python_EXECUTABLE} -c \"import site, sys; print(any(p.rstrip('/') == sys.argv[1].rstrip('/') for p in site.getsitepackages()))\" \"\${site}\"
                  OUTPUT_VARIABLE found OUTPUT_STRIP_TRAILING_WHITESPACE)
  if(found STREQUAL \"True\")
    message(STATUS \"gerosim Python package: \${site}/gerosim (${Python_EXECUTABLE} finds it)\")
  else()
    message(STATUS \"gerosim Python package: \${site}/gerosim; ${Python_EXECUTABLE} looks elsewhere: export PYTHONPATH=\${site}\")
  endif()")
