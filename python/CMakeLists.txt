# python/ — the Python module `vdbvox` (a front end, like tools/): the
# extension `vdbvox._vdbvox` built with nanobind from the same static
# libraries the executable links, plus the pure-Python package around it.
#
# Two ways in, one build system: `pip install .` (scikit-build-core runs this
# CMake project with VDBVOX_WITH_PYTHON=ON and installs the `python` component),
# and scripts/test.sh, which builds it inside build/ and points the venv
# build/venv at build/python.  docs/PYTHON.md is the user's guide.
find_package(Python 3.9 REQUIRED COMPONENTS Interpreter Development.Module)
if(NOT nanobind_DIR)
  execute_process(COMMAND "${Python_EXECUTABLE}" -m nanobind --cmake_dir
                  OUTPUT_VARIABLE _vdbvox_nanobind_dir OUTPUT_STRIP_TRAILING_WHITESPACE
                  RESULT_VARIABLE _vdbvox_nanobind_rc ERROR_QUIET)
  if(NOT _vdbvox_nanobind_rc EQUAL 0)
    message(FATAL_ERROR "VDBVOX_WITH_PYTHON needs nanobind in ${Python_EXECUTABLE}: "
                        "'${Python_EXECUTABLE} -m pip install nanobind' (scripts/test.sh does this in build/venv)")
  endif()
  set(nanobind_DIR "${_vdbvox_nanobind_dir}")
endif()
find_package(nanobind CONFIG REQUIRED)

# Where the importable package is assembled in the build tree.
set(VDBVOX_PYTHON_PACKAGE_DIR ${PROJECT_BINARY_DIR}/python/vdbvox)

nanobind_add_module(vdbvox_python NB_STATIC NOSTRIP
  src/module.cpp
  src/py_convert.cpp
  src/py_volume.cpp
  src/py_voxelize.cpp
  src/py_render.cpp
  src/py_batch.cpp
)
target_link_libraries(vdbvox_python PRIVATE
  vdbvox_frontend vdbvox_backends vdbvox_volume vdbvox_mesh vdbvox_procedural vdbvox_render
  vdbvox_image vdbvox_octree vdbvox_vdb vdbvox_warnings)
target_compile_definitions(vdbvox_python PRIVATE VDBVOX_VERSION="${PROJECT_VERSION}")
# nanobind's headers as system headers: our warning flags are for our code.
if(TARGET nanobind-static)
  set_target_properties(nanobind-static PROPERTIES SYSTEM ON)
endif()
set_target_properties(vdbvox_python PROPERTIES
  OUTPUT_NAME _vdbvox
  LIBRARY_OUTPUT_DIRECTORY ${VDBVOX_PYTHON_PACKAGE_DIR})
vdbvox_glue_code(vdbvox_python)
# The image plugin is found beside the module (image_io.cpp): build it first.
vdbvox_build_before(vdbvox_python vdbvox_image_oiio)

# The pure-Python files, copied beside the module whenever they change.
set(_vdbvox_py_files __init__.py batch.py py.typed)
set(_vdbvox_py_outputs)
foreach(f IN LISTS _vdbvox_py_files)
  add_custom_command(OUTPUT ${VDBVOX_PYTHON_PACKAGE_DIR}/${f}
                     COMMAND ${CMAKE_COMMAND} -E copy ${CMAKE_CURRENT_SOURCE_DIR}/vdbvox/${f}
                             ${VDBVOX_PYTHON_PACKAGE_DIR}/${f}
                     DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/vdbvox/${f})
  list(APPEND _vdbvox_py_outputs ${VDBVOX_PYTHON_PACKAGE_DIR}/${f})
endforeach()
add_custom_target(vdbvox_python_files ALL DEPENDS ${_vdbvox_py_outputs})
add_dependencies(vdbvox_python vdbvox_python_files)

# The stub editors complete from, generated from the module's own signatures
# and docstrings (so it cannot drift from them).
nanobind_add_stub(vdbvox_python_stub
  MODULE vdbvox._vdbvox
  OUTPUT ${VDBVOX_PYTHON_PACKAGE_DIR}/_vdbvox.pyi
  PYTHON_PATH ${PROJECT_BINARY_DIR}/python
  DEPENDS vdbvox_python vdbvox_python_files)

install(TARGETS vdbvox_python LIBRARY DESTINATION vdbvox COMPONENT python)
install(TARGETS vdbvox_image_oiio LIBRARY DESTINATION vdbvox COMPONENT python)
install(FILES ${VDBVOX_PYTHON_PACKAGE_DIR}/_vdbvox.pyi DESTINATION vdbvox COMPONENT python)

if(VDBVOX_BUILD_TESTS)
  # The pytest suite, one ctest entry per file (so ctest -j spreads them).
  execute_process(COMMAND "${Python_EXECUTABLE}" -c "import numpy, pytest"
                  RESULT_VARIABLE _vdbvox_pytest_rc OUTPUT_QUIET ERROR_QUIET)
  if(NOT _vdbvox_pytest_rc EQUAL 0)
    message(WARNING "python tests: ${Python_EXECUTABLE} lacks numpy or pytest; "
                    "scripts/test.sh installs them into build/venv")
  endif()
  file(GLOB _vdbvox_py_tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/tests/test_*.py)
  foreach(t IN LISTS _vdbvox_py_tests)
    get_filename_component(_name ${t} NAME_WE)
    add_test(NAME python_${_name}
             COMMAND ${Python_EXECUTABLE} -m pytest -q -p no:cacheprovider ${t}
             WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/tests)
    set_tests_properties(python_${_name} PROPERTIES LABELS "python" TIMEOUT 600
      ENVIRONMENT "PYTHONPATH=${PROJECT_BINARY_DIR}/python;PYTHONDONTWRITEBYTECODE=1;VDBVOX_EXE=$<TARGET_FILE:vdbvox>;VDBVOX_SHARED_DATA_DIR=${VDBVOX_SHARED_DATA_DIR};VDBVOX_SOURCE_DIR=${PROJECT_SOURCE_DIR}")
  endforeach()
  # `pip install .` from a clean clone into a fresh venv, and the suite
  # against the installed package: ~10-15 min, so outside the default run.
  add_test(NAME python_pip_install
           COMMAND ${PROJECT_SOURCE_DIR}/scripts/check-pip-install.sh $<TARGET_FILE:vdbvox>)
  set_tests_properties(python_pip_install PROPERTIES LABELS install TIMEOUT 3600)
  # Its GIL test is a timing ratio on the machine's 2 cores: alone, so other
  # tests do not take a core from one of its two threads.
  if(TEST python_test_threads)
    set_tests_properties(python_test_threads PROPERTIES RUN_SERIAL TRUE)
  endif()
  # vdbvox.batch on a local Ray cluster (skips when Ray is not installed).
  if(TEST python_test_batch_ray)
    set_tests_properties(python_test_batch_ray PROPERTIES LABELS "python;ray")
  endif()
  # `vdbvox view` in headless Chromium (Debian's chromium + chromium-driver,
  # Selenium from the venv); exits 77 (skipped) where any is missing.
  add_test(NAME browser_viewer
           COMMAND ${Python_EXECUTABLE} ${PROJECT_SOURCE_DIR}/tests/browser/test_viewer.py $<TARGET_FILE:vdbvox>
                   ${VDBVOX_SHARED_DATA_DIR})
  set_tests_properties(browser_viewer PROPERTIES LABELS "cli;browser" TIMEOUT 300 SKIP_RETURN_CODE 77)
endif()

if(VDBVOX_BUILD_BENCHMARKS)
  # Python overhead over the C++ core (the benchmark suite's helper from benchmarks/).
  vdbvox_register_benchmark(bench_python
    COMMAND ${PROJECT_SOURCE_DIR}/benchmarks/bench_python.sh ${Python_EXECUTABLE} ${VDBVOX_SHARED_DATA_DIR})
  # Jobs per second of a 50-mesh manifest: the CLI's batch and vdbvox.batch on Ray.
  vdbvox_register_benchmark(bench_batch
    COMMAND ${PROJECT_SOURCE_DIR}/benchmarks/bench_batch.sh ${Python_EXECUTABLE} $<TARGET_FILE:vdbvox>
            ${VDBVOX_SHARED_DATA_DIR})
  # `vdbvox view` in headless Chromium: drag-to-frame and refinement times (issue 25).
  vdbvox_register_benchmark(bench_view
    COMMAND ${PROJECT_SOURCE_DIR}/benchmarks/bench_view.sh ${Python_EXECUTABLE} $<TARGET_FILE:vdbvox>
            ${VDBVOX_SHARED_DATA_DIR})
  set_property(TEST bench_python bench_python_quick bench_batch bench_batch_quick APPEND PROPERTY
               ENVIRONMENT "PYTHONPATH=${PROJECT_BINARY_DIR}/python")
endif()
