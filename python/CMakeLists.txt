# The Python bindings: the importable package `macdec` in <build>/python (PYTHONPATH=build/python),
# installed by `cmake --install` under the prefix's site-packages (MACDEC_PYTHON_INSTALL_DIR).
# The extension is thin: every computation is the C++ library's.
set(macdec_python_dir ${PROJECT_BINARY_DIR}/python)

# NO_EXTRAS: no LTO (link time on 2 shared cores) and no stripping.
pybind11_add_module(macdec_python MODULE NO_EXTRAS
  src/module.cpp
  src/env_sar.cpp
  src/env_dpomdp.cpp
  src/data.cpp
  src/batch.cpp
  src/learn.cpp
)
set_target_properties(macdec_python PROPERTIES
  OUTPUT_NAME _macdec
  LIBRARY_OUTPUT_DIRECTORY ${macdec_python_dir}/macdec)
target_include_directories(macdec_python PRIVATE ${PROJECT_SOURCE_DIR})
# GCC 12's -Wrestrict misfires on inlined std::string concatenation at -O3 (GCC bug 105329).
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
  target_compile_options(macdec_python PRIVATE -Wno-restrict)
endif()
target_link_libraries(macdec_python PRIVATE macdec_experiments macdec_models macdec_learning macdec_engine
                      nlohmann_json::nlohmann_json macdec_warnings)

# The pure-Python part of the package, copied into the build tree (re-copied when it changes).
set(macdec_python_files __init__.py)
foreach(f ${macdec_python_files})
  configure_file(macdec/${f} ${macdec_python_dir}/macdec/${f} COPYONLY)
endforeach()

set(MACDEC_PYTHON_INSTALL_DIR
    "${CMAKE_INSTALL_LIBDIR}/python${Python3_VERSION_MAJOR}.${Python3_VERSION_MINOR}/site-packages"
    CACHE STRING "Where `cmake --install` puts the macdec Python package, relative to the prefix")
# The installed extension finds the installed libraries relative to itself.
file(RELATIVE_PATH macdec_python_rpath "/${MACDEC_PYTHON_INSTALL_DIR}/macdec" "/${CMAKE_INSTALL_LIBDIR}")
set_target_properties(macdec_python PROPERTIES INSTALL_RPATH "$ORIGIN/${macdec_python_rpath}")
install(TARGETS macdec_python LIBRARY DESTINATION ${MACDEC_PYTHON_INSTALL_DIR}/macdec)
foreach(f ${macdec_python_files})
  install(FILES macdec/${f} DESTINATION ${MACDEC_PYTHON_INSTALL_DIR}/macdec)
endforeach()
