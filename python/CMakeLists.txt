# The nhtrack Python package: the compiled _nhtrack extension (pybind11) and the pure-Python
# nhtrack/ files, assembled in <build dir>/python/nhtrack/ so that PYTHONPATH=<build dir>/python
# imports it, and installed under <prefix>/${NHTRACK_PYTHON_INSTALL_DIR}/nhtrack.
set(NHTRACK_PYTHON_PACKAGE_DIR ${PROJECT_BINARY_DIR}/python/nhtrack)

pybind11_add_module(_nhtrack MODULE src/module.cpp src/value_types.cpp src/bind_step.cpp
  src/fast_methods.cpp
  src/bind_run.cpp src/bind_plant.cpp src/bind_controller.cpp)
# the static library's private dependencies (yaml-cpp, MuJoCo) come with it; yaml-cpp is also
# used here for Scenario.to_dict()
target_link_libraries(_nhtrack PRIVATE nhtrack::nhtrack yaml-cpp)
target_compile_options(_nhtrack PRIVATE -Wall -Wextra -Wno-sign-conversion)
# two unity batches: each binding file parses and instantiates the same pybind11 and Eigen headers
set_target_properties(_nhtrack PROPERTIES UNITY_BUILD ${NHTRACK_UNITY_BUILD} UNITY_BUILD_BATCH_SIZE 4)
set_target_properties(_nhtrack PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${NHTRACK_PYTHON_PACKAGE_DIR})

set(NHTRACK_PYTHON_FILES __init__.py _plot.py _nhtrack.pyi py.typed)
foreach(f ${NHTRACK_PYTHON_FILES})
  configure_file(nhtrack/${f} ${NHTRACK_PYTHON_PACKAGE_DIR}/${f} COPYONLY)
endforeach()

# the installed package finds its prefix's share/nhtrack/ (scenarios, models) from here
file(RELATIVE_PATH NHTRACK_PYTHON_TO_PREFIX /prefix/${NHTRACK_PYTHON_INSTALL_DIR}/nhtrack /prefix)
file(WRITE ${PROJECT_BINARY_DIR}/python_install/_install.py
  "# Written by CMake at install time: where this package's prefix is, relative to it.\n"
  "PREFIX_FROM_PACKAGE = \"${NHTRACK_PYTHON_TO_PREFIX}\"\n")

install(TARGETS _nhtrack LIBRARY DESTINATION ${NHTRACK_PYTHON_INSTALL_DIR}/nhtrack)
list(TRANSFORM NHTRACK_PYTHON_FILES PREPEND nhtrack/)
install(FILES ${NHTRACK_PYTHON_FILES} ${PROJECT_BINARY_DIR}/python_install/_install.py
  DESTINATION ${NHTRACK_PYTHON_INSTALL_DIR}/nhtrack)
