# The Python module `mndq` (docs/python.md): the C++ extension _mndq (pybind11, Debian's
# pybind11-dev) and the pure-Python package around it. The build tree holds the package as
# build/python/mndq/ (PYTHONPATH=build/python); cmake --install puts it in
# <prefix>/${MNDQ_PYTHON_INSTALL_DIR}/mndq.
#
# Debian's python3 (/usr/bin/python3), whose numpy and pytest the setup installs, not another
# python3 found first on PATH (a pyenv): the module is built for one interpreter.
if(NOT Python3_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python3_EXECUTABLE /usr/bin/python3)
endif()
find_package(Python3 REQUIRED COMPONENTS Interpreter Development.Module NumPy)
set(PYBIND11_FINDPYTHON ON)
find_package(pybind11 CONFIG REQUIRED)

set(MNDQ_PYTHON_DIR ${CMAKE_BINARY_DIR}/python/mndq)
pybind11_add_module(_mndq MODULE mndq_module.cc step_info.cc)
target_include_directories(_mndq PRIVATE ${PROJECT_SOURCE_DIR})
# numpy's headers for the array's fields (python/array_pool.h); the module uses numpy through
# pybind11 otherwise.
target_include_directories(_mndq SYSTEM PRIVATE ${Python3_NumPy_INCLUDE_DIRS})
target_compile_options(_mndq PRIVATE ${MNDQ_WARNINGS})
target_link_libraries(_mndq PRIVATE mndq_learner_lib mndq_run)
set_target_properties(_mndq PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${MNDQ_PYTHON_DIR})

# The package's Python files, linked into the build tree (edits show at once).
file(GLOB MNDQ_PY_FILES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/mndq/*.py)
file(MAKE_DIRECTORY ${MNDQ_PYTHON_DIR})
foreach(f ${MNDQ_PY_FILES})
  get_filename_component(name ${f} NAME)
  file(CREATE_LINK ${f} ${MNDQ_PYTHON_DIR}/${name} SYMBOLIC)
endforeach()

# Debian's python3 looks in /usr/lib/python3/dist-packages (the .deb's prefix /usr); another
# prefix P needs PYTHONPATH=P/lib/python3/dist-packages.
set(MNDQ_PYTHON_INSTALL_DIR lib/python3/dist-packages CACHE STRING
    "where cmake --install puts the Python package mndq, under the prefix")
install(TARGETS _mndq LIBRARY DESTINATION ${MNDQ_PYTHON_INSTALL_DIR}/mndq)
install(FILES ${MNDQ_PY_FILES} DESTINATION ${MNDQ_PYTHON_INSTALL_DIR}/mndq)
