# The Python module (docs/python.md): the package grainhodge in <build>/python, made of the compiled
# grainhodge._core (pybind11, the stage libraries) and the pure-Python grainhodge/__init__.py.
# `import grainhodge` works with <build>/python on sys.path: scripts/setup.sh adds it with a .pth
# file; `cmake --install` puts the package into <prefix>/lib/python3/dist-packages.
set(gh_python_dir ${PROJECT_BINARY_DIR}/python/grainhodge)
pybind11_add_module(gh_python MODULE NO_EXTRAS src/module.cpp src/engine.cpp src/compression.cpp src/hhd.cpp)
target_link_libraries(gh_python PRIVATE grainhodge OpenMP::OpenMP_CXX)
set_target_properties(gh_python PROPERTIES OUTPUT_NAME _core LIBRARY_OUTPUT_DIRECTORY ${gh_python_dir})

file(GLOB gh_python_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/grainhodge/*.py)
foreach(f ${gh_python_sources})
  get_filename_component(name ${f} NAME)
  configure_file(${f} ${gh_python_dir}/${name} COPYONLY)
endforeach()

install(TARGETS gh_python LIBRARY DESTINATION lib/python3/dist-packages/grainhodge)
install(FILES ${gh_python_sources} DESTINATION lib/python3/dist-packages/grainhodge)
