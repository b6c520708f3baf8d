# SPDX-License-Identifier: Apache-2.0
cmake_minimum_required(VERSION 3.16)
project(meshsimp VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
# Determinism: no contraction of a*b+c into FMA, so every machine and build
# computes the same collapse order and writes the same bytes.
add_compile_options(-ffp-contract=off -Wall -Wextra)
# The stage libraries are linked into libmeshsimp.so and the Python module too.
set(CMAKE_POSITION_INDEPENDENT_CODE ON)

# Sanitizer configuration (CI's second build): ASan + UBSan on everything we
# compile; UBSan findings abort so the test fails. Embree/TBB/OpenMesh stay
# uninstrumented system libraries (ASan still checks our side of each call).
option(MESHSIMP_SANITIZE "Build with -fsanitize=address,undefined" OFF)
# libFuzzer targets in fuzz/ (clang only): the library is built with coverage
# instrumentation and ASan/UBSan, the targets link -fsanitize=fuzzer.
option(MESHSIMP_FUZZ "Build the libFuzzer targets in fuzz/ (needs clang)" OFF)
if(MESHSIMP_SANITIZE OR MESHSIMP_FUZZ)
  add_compile_options(-fsanitize=address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()
if(MESHSIMP_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "MESHSIMP_FUZZ needs clang: -DCMAKE_CXX_COMPILER=clang++-14 -DCMAKE_C_COMPILER=clang-14")
  endif()
  add_compile_options(-fsanitize=fuzzer-no-link)
endif()

find_package(OpenMesh CONFIG REQUIRED)
find_package(embree 3 CONFIG REQUIRED)
find_package(TBB REQUIRED)
find_package(ZLIB REQUIRED)
find_package(Eigen3 REQUIRED NO_MODULE)
find_package(nlohmann_json 3 REQUIRED)
find_package(CLI11 CONFIG REQUIRED)
find_package(HDF5 REQUIRED COMPONENTS C)
find_package(TinyGLTF CONFIG REQUIRED)  # glTF output: Debian's libtinygltf-dev

# Library stages (docs/architecture.md). Each folder is one stage and one
# static library, linked only to the stages below it. A stage compiles against
# a view of the headers (build/stage_headers/<target>/) that holds its own
# folder's headers; the views of the stages it links come with them, so an
# #include of a stage above (or beside) it is "No such file" at build time.
set(stage_views ${PROJECT_BINARY_DIR}/stage_headers)
function(meshsimp_stage target folder)
  cmake_parse_arguments(STAGE "" "" "DEPENDS;PRIVATE_DEPENDS" ${ARGN})
  file(GLOB sources CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/${folder}/*.cpp)
  file(GLOB headers CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/${folder}/*.h)
  set(view ${stage_views}/${target})
  file(REMOVE_RECURSE ${view})
  file(MAKE_DIRECTORY ${view}/${folder})
  foreach(header ${headers})
    get_filename_component(name ${header} NAME)
    file(CREATE_LINK ${header} ${view}/${folder}/${name} SYMBOLIC)
  endforeach()
  add_library(${target} STATIC ${sources})
  target_include_directories(${target} PUBLIC ${view})
  target_link_libraries(${target} PUBLIC ${STAGE_DEPENDS} PRIVATE ${STAGE_PRIVATE_DEPENDS})
endfunction()

# Bottom to top; DEPENDS names only stages listed before.
meshsimp_stage(meshsimp_mesh mesh DEPENDS OpenMeshCore TBB::tbb)
target_compile_definitions(meshsimp_mesh PUBLIC _USE_MATH_DEFINES MESHSIMP_VERSION="${PROJECT_VERSION}")
meshsimp_stage(meshsimp_mesh_io mesh/io DEPENDS meshsimp_mesh PRIVATE_DEPENDS ZLIB::ZLIB TinyGLTF::TinyGLTF)
meshsimp_stage(meshsimp_distance distance DEPENDS meshsimp_mesh embree)
meshsimp_stage(meshsimp_audit audit DEPENDS meshsimp_distance meshsimp_mesh_io)
meshsimp_stage(meshsimp_local_simplify local_simplify DEPENDS meshsimp_distance Eigen3::Eigen)
meshsimp_stage(meshsimp_storage storage DEPENDS meshsimp_mesh nlohmann_json::nlohmann_json ${HDF5_C_LIBRARIES})
target_include_directories(meshsimp_storage PRIVATE ${HDF5_INCLUDE_DIRS})
meshsimp_stage(meshsimp_partition partition DEPENDS meshsimp_storage meshsimp_mesh_io PRIVATE_DEPENDS ZLIB::ZLIB)
meshsimp_stage(meshsimp_region region DEPENDS meshsimp_local_simplify meshsimp_storage)
meshsimp_stage(meshsimp_stitch stitch DEPENDS meshsimp_region)
meshsimp_stage(meshsimp_pipeline pipeline DEPENDS meshsimp_stitch meshsimp_partition meshsimp_mesh_io)

# The public C++ interface (docs/api.md): api/meshsimp.cpp over the stages,
# seen through include/meshsimp/meshsimp.h and the exceptions of mesh/errors.h
# (installed as meshsimp/errors.h), the only headers in its view. Static for
# the Python module; shared as the installed libmeshsimp.so (meshsimp::meshsimp),
# which carries its dependencies itself: a program links it and nothing else.
set(api_view ${stage_views}/meshsimp_api)
file(REMOVE_RECURSE ${api_view})
file(MAKE_DIRECTORY ${api_view}/meshsimp)
file(CREATE_LINK ${PROJECT_SOURCE_DIR}/include/meshsimp/meshsimp.h ${api_view}/meshsimp/meshsimp.h SYMBOLIC)
file(CREATE_LINK ${PROJECT_SOURCE_DIR}/mesh/errors.h ${api_view}/meshsimp/errors.h SYMBOLIC)
include(GNUInstallDirs)
add_library(meshsimp_api STATIC api/meshsimp.cpp)
add_library(meshsimp_library SHARED api/meshsimp.cpp)
foreach(target meshsimp_api meshsimp_library)
  target_include_directories(${target} PUBLIC $<BUILD_INTERFACE:${api_view}> $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
  target_link_libraries(${target} PRIVATE meshsimp_pipeline meshsimp_audit)
endforeach()
set_target_properties(meshsimp_library PROPERTIES OUTPUT_NAME meshsimp EXPORT_NAME meshsimp
  VERSION ${PROJECT_VERSION} SOVERSION ${PROJECT_VERSION_MAJOR}.${PROJECT_VERSION_MINOR})
add_library(meshsimp::meshsimp ALIAS meshsimp_library)

# The command-line plumbing shared by both executables (apps/cli.h).
add_library(meshsimp_cli STATIC apps/cli.cpp)
target_include_directories(meshsimp_cli PUBLIC ${stage_views}/meshsimp_cli)
file(MAKE_DIRECTORY ${stage_views}/meshsimp_cli/apps)
file(CREATE_LINK ${PROJECT_SOURCE_DIR}/apps/cli.h ${stage_views}/meshsimp_cli/apps/cli.h SYMBOLIC)
target_link_libraries(meshsimp_cli PUBLIC meshsimp_mesh_io nlohmann_json::nlohmann_json CLI11::CLI11)

file(GLOB command_sources CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/apps/cmd_*.cpp)
add_executable(meshsimp apps/main.cpp ${command_sources})
target_link_libraries(meshsimp PRIVATE meshsimp_cli meshsimp_pipeline meshsimp_audit)

# Cluster runner (docs/cluster.md), built when MPI is found; only this target sees MPI.
find_package(MPI COMPONENTS C)
if(MPI_C_FOUND)
  add_executable(meshsimp-mpi mpi/meshsimp_mpi.cpp)
  target_link_libraries(meshsimp-mpi PRIVATE meshsimp_cli meshsimp_pipeline MPI::MPI_C)
  # The C API only: no deprecated C++ bindings from mpi.h (OpenMPI would need libmpi_cxx).
  target_compile_definitions(meshsimp-mpi PRIVATE OMPI_SKIP_MPICXX MPICH_SKIP_MPICXX)
endif()

# The Python module (python/, docs/api.md), on when pybind11 is found: built
# for the system interpreter, whose packages hold Debian's numpy and pybind11
# (not for the first python3 on PATH); -DPython_EXECUTABLE=... for another.
# Off in the sanitizer builds (python3 itself is not instrumented).
if(NOT DEFINED Python_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python_EXECUTABLE /usr/bin/python3)
endif()
set(PYBIND11_FINDPYTHON ON)
set(python_default OFF)
if(NOT MESHSIMP_SANITIZE AND NOT MESHSIMP_FUZZ)
  # The interpreter's headers first: pybind11's config requires them, and fails the configuration without.
  find_package(Python 3.6 QUIET COMPONENTS Interpreter Development.Module)
  if(Python_FOUND)
    find_package(pybind11 2.6 CONFIG QUIET)
    set(python_default ${pybind11_FOUND})
  endif()
endif()
option(MESHSIMP_PYTHON "Build the Python module (needs pybind11 and python3-dev)" ${python_default})
if(MESHSIMP_PYTHON)
  find_package(Python 3.6 REQUIRED COMPONENTS Interpreter Development.Module)
  find_package(pybind11 2.6 CONFIG REQUIRED)
  # build/python/meshsimp/ is the package as installed.
  pybind11_add_module(_meshsimp python/module.cpp)
  target_link_libraries(_meshsimp PRIVATE meshsimp_api)
  set_target_properties(_meshsimp PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/python/meshsimp)
  configure_file(python/meshsimp/__init__.py ${PROJECT_BINARY_DIR}/python/meshsimp/__init__.py COPYONLY)
  # Under the prefix where the interpreter looks (Debian: lib/python3.X/dist-packages).
  execute_process(COMMAND ${Python_EXECUTABLE} -c
    "import sys; print('lib/python%d.%d/' % sys.version_info[:2] + ('dist' if any(p.endswith('/dist-packages') for p in sys.path) else 'site') + '-packages')"
    OUTPUT_VARIABLE python_site OUTPUT_STRIP_TRAILING_WHITESPACE)
  set(MESHSIMP_PYTHON_INSTALL_DIR ${python_site} CACHE STRING "Python package directory, relative to the install prefix")
  install(TARGETS _meshsimp LIBRARY DESTINATION ${MESHSIMP_PYTHON_INSTALL_DIR}/meshsimp)
  install(FILES python/meshsimp/__init__.py DESTINATION ${MESHSIMP_PYTHON_INSTALL_DIR}/meshsimp)
endif()

# cmake --install (docs/api.md): the executables, libmeshsimp.so, the public
# headers and the CMake package (find_package(meshsimp CONFIG): meshsimpConfig.cmake,
# its version file, the exported target meshsimp::meshsimp).
install(TARGETS meshsimp RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
if(TARGET meshsimp-mpi)
  install(TARGETS meshsimp-mpi RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
endif()
install(TARGETS meshsimp_library EXPORT meshsimpTargets LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(FILES include/meshsimp/meshsimp.h mesh/errors.h DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/meshsimp)
install(FILES LICENSE data/README.md DESTINATION ${CMAKE_INSTALL_DOCDIR})
set(package_dir ${CMAKE_INSTALL_LIBDIR}/cmake/meshsimp)
install(EXPORT meshsimpTargets NAMESPACE meshsimp:: DESTINATION ${package_dir})
include(CMakePackageConfigHelpers)
configure_package_config_file(cmake/meshsimpConfig.cmake.in meshsimpConfig.cmake INSTALL_DESTINATION ${package_dir})
write_basic_package_version_file(meshsimpConfigVersion.cmake COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/meshsimpConfig.cmake ${PROJECT_BINARY_DIR}/meshsimpConfigVersion.cmake
        DESTINATION ${package_dir})

# The Debian package: `cpack -G DEB` in the build directory writes
# meshsimp_<version>_amd64.deb of the install above under /usr; Depends come
# from the shared libraries the binaries link (dpkg-shlibdeps), plus the
# interpreter and numpy of the Python module.
set(CPACK_PACKAGE_NAME meshsimp)
set(CPACK_PACKAGE_CONTACT "meshsimp maintainers")
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY "accurate out-of-core triangle-mesh simplification (AMQE/SMQE) and measurement")
set(CPACK_RESOURCE_FILE_LICENSE ${PROJECT_SOURCE_DIR}/LICENSE)
set(CPACK_PACKAGING_INSTALL_PREFIX /usr)
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)
set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS ON)
set(CPACK_DEBIAN_PACKAGE_SECTION science)
if(MESHSIMP_PYTHON)
  math(EXPR python_next "${Python_VERSION_MINOR} + 1")
  set(CPACK_DEBIAN_PACKAGE_DEPENDS
      "python3 (>= ${Python_VERSION_MAJOR}.${Python_VERSION_MINOR}), python3 (<< ${Python_VERSION_MAJOR}.${python_next}), python3-numpy")
endif()
include(CPack)

# Helper tools of the benchmarks (bench/README.md); not needed to build or test.
option(MESHSIMP_BUILD_BENCH_TOOLS "Build bench/loop_subdivide and bench/seam_error" OFF)
if(MESHSIMP_BUILD_BENCH_TOOLS)
  add_executable(loop_subdivide bench/loop_subdivide.cpp)
  target_link_libraries(loop_subdivide PRIVATE ZLIB::ZLIB)
  add_executable(seam_error bench/seam_error.cpp)
  target_link_libraries(seam_error PRIVATE meshsimp_distance meshsimp_mesh_io meshsimp_storage)
endif()

option(MESHSIMP_BUILD_TESTS "Build the GoogleTest suite" ON)
if(MESHSIMP_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  file(GLOB test_sources CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/tests/*_test.cpp)
  add_executable(meshsimp_tests ${test_sources})
  target_include_directories(meshsimp_tests PRIVATE ${PROJECT_SOURCE_DIR})  # tests/support/
  target_link_libraries(meshsimp_tests PRIVATE meshsimp_api meshsimp_pipeline meshsimp_audit GTest::gtest_main)
  target_compile_definitions(meshsimp_tests PRIVATE
    MESHSIMP_TEST_DATA="${PROJECT_SOURCE_DIR}/tests/data"
    MESHSIMP_BINARY="$<TARGET_FILE:meshsimp>")
  add_dependencies(meshsimp_tests meshsimp)
  include(GoogleTest)
  gtest_discover_tests(meshsimp_tests DISCOVERY_TIMEOUT 60)
  # Cluster execution (docs/cluster.md): mpirun runs, and the Slurm array script's tasks.
  # Exit code 77 = skipped (no MPI at configure time, or no mpirun).
  set(mpi_binary "")
  if(TARGET meshsimp-mpi)
    set(mpi_binary $<TARGET_FILE:meshsimp-mpi>)
  endif()
  add_test(NAME cluster.mpi_runner COMMAND bash ${PROJECT_SOURCE_DIR}/tests/mpi/run_mpi_test.sh
           $<TARGET_FILE:meshsimp> "${mpi_binary}"
           "${MPIEXEC_EXECUTABLE}" ${PROJECT_SOURCE_DIR}/tests/data)
  add_test(NAME cluster.slurm_script_emulated COMMAND bash ${PROJECT_SOURCE_DIR}/tests/slurm/run_slurm_test.sh
           --emulate $<TARGET_FILE:meshsimp> ${PROJECT_SOURCE_DIR}/tests/data)
  set_tests_properties(cluster.mpi_runner cluster.slurm_script_emulated PROPERTIES SKIP_RETURN_CODE 77)
  # The Khronos glTF validator on meshsimp's .glb/.gltf (skipped without node and npm's gltf-validator).
  add_test(NAME gltf.validator COMMAND bash ${PROJECT_SOURCE_DIR}/tests/gltf/run_validator.sh
           $<TARGET_FILE:meshsimp> ${PROJECT_SOURCE_DIR}/tests/data)
  set_tests_properties(gltf.validator PROPERTIES SKIP_RETURN_CODE 77)
  if(MESHSIMP_SANITIZE)
    # OpenMPI's own start-up allocations (libmpi, its dlopen'ed components)
    # are never freed; LeakSanitizer would fail every mpirun. ASan and UBSan
    # stay on for this test.
    set_tests_properties(cluster.mpi_runner PROPERTIES ENVIRONMENT "ASAN_OPTIONS=detect_leaks=0")
  endif()
  # `meshsimp measure` against MeshLab's Hausdorff filter with Metro's sample
  # composition (docs/measure.md): max, mean and RMS of both directions within
  # 1% on fandisk and bones simplified to 10% and 2%. The simplified meshes are
  # fixed files (tests/data/meshlab_pairs, made by plain smqe at 6d6f61d): a
  # sampled max is only as close as the nearest sample (docs/measure.md), so
  # a new engine output can move it by 1.4% (bones 10% by qem) while mean and
  # RMS stay within 0.4%. Skipped (77) without meshlabserver / xvfb-run. 50 x
  # the face count keeps MeshLab's Monte Carlo noise well under the tolerance.
  add_test(NAME measure.meshlab_agreement
           COMMAND python3 ${PROJECT_SOURCE_DIR}/scripts/check/crosscheck_meshlab.py
                   --build $<TARGET_FILE_DIR:meshsimp> --out ${CMAKE_BINARY_DIR}/measure_meshlab_test
                   --no-default-models --model bones=${PROJECT_SOURCE_DIR}/tests/data/bones.off
                   --model fandisk=${PROJECT_SOURCE_DIR}/tests/data/fandisk.off
                   --targets 10,2 --samples-factor 50 --fixed-outputs ${PROJECT_SOURCE_DIR}/tests/data/meshlab_pairs)
  set_tests_properties(measure.meshlab_agreement PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 900)
  # The layering holds (docs/architecture.md): with the mesh/ stage's header
  # view, a header of distance/ is not found.
  add_test(NAME Layering.UpwardIncludeDoesNotCompile
           COMMAND ${CMAKE_CXX_COMPILER} -std=c++17 -fsyntax-only -I${stage_views}/meshsimp_mesh
                   ${PROJECT_SOURCE_DIR}/tests/layering/upward_include.cpp)
  set_tests_properties(Layering.UpwardIncludeDoesNotCompile PROPERTIES
    PASS_REGULAR_EXPRESSION "surface_index.h.*(No such file|not found)")
  # Every source file carries the SPDX line (LICENSE); the second test feeds
  # the check a file without it, so the first one can fail.
  add_test(NAME License.SpdxLineInEverySource COMMAND bash ${PROJECT_SOURCE_DIR}/scripts/check/spdx.sh ${PROJECT_SOURCE_DIR})
  file(WRITE ${CMAKE_BINARY_DIR}/spdx_missing/unlicensed.cpp "int main() { return 0; }\n")
  add_test(NAME License.SpdxCheckNamesAFileWithoutIt COMMAND bash ${PROJECT_SOURCE_DIR}/scripts/check/spdx.sh ${CMAKE_BINARY_DIR}/spdx_missing)
  set_tests_properties(License.SpdxCheckNamesAFileWithoutIt PROPERTIES PASS_REGULAR_EXPRESSION "unlicensed.cpp: no 'SPDX")
  # The output audit (docs/AUDIT.md) from engine_bench's CSV and run folder,
  # an earlier AUDIT.md's rows kept beside the new ones (issue 12).
  add_test(NAME Scripts.AuditOutputsFromEngineBench
           COMMAND python3 ${PROJECT_SOURCE_DIR}/scripts/check/audit_outputs_test.py $<TARGET_FILE:meshsimp>)
  # The installed tree as a program uses it (docs/api.md): cmake --install into
  # a scratch prefix, tests/consumer configured with find_package(meshsimp),
  # built and run; its output against the installed command's. Not in the
  # sanitizer builds (the consumer would need their runtime).
  if(NOT MESHSIMP_SANITIZE AND NOT MESHSIMP_FUZZ)
    add_test(NAME install.cxx_consumer COMMAND bash ${PROJECT_SOURCE_DIR}/tests/consumer/run_consumer_test.sh
             ${CMAKE_COMMAND} ${CMAKE_BINARY_DIR} ${PROJECT_SOURCE_DIR}/tests/data)
    set_tests_properties(install.cxx_consumer PROPERTIES TIMEOUT 600)
  endif()
  if(MESHSIMP_PYTHON)
    add_test(NAME python.pytest COMMAND ${Python_EXECUTABLE} -m pytest -q -p no:cacheprovider ${PROJECT_SOURCE_DIR}/python/tests)
    set_tests_properties(python.pytest PROPERTIES TIMEOUT 600 ENVIRONMENT
      "PYTHONPATH=${PROJECT_BINARY_DIR}/python;PYTHONDONTWRITEBYTECODE=1;MESHSIMP_BINARY=$<TARGET_FILE:meshsimp>;MESHSIMP_SOURCE=${PROJECT_SOURCE_DIR}")
    add_test(NAME python.pip_install COMMAND bash ${PROJECT_SOURCE_DIR}/python/tests/pip_install_test.sh
             ${Python_EXECUTABLE} ${CMAKE_BINARY_DIR} ${PROJECT_SOURCE_DIR})
    set_tests_properties(python.pip_install PROPERTIES TIMEOUT 600)
  endif()
  # A short fault-injection run (docs/robustness.md): random SIGKILLs over the
  # stages, byte flips in job files, disk full when root, single-bit flips in
  # the job files' metadata (h5_raw_ranges maps the raw data to leave out);
  # bench runs 24 kills and 2000 bit flips.
  add_executable(h5_raw_ranges bench/h5_raw_ranges.cpp)
  target_include_directories(h5_raw_ranges PRIVATE ${HDF5_INCLUDE_DIRS})
  target_link_libraries(h5_raw_ranges PRIVATE ${HDF5_C_LIBRARIES})
  add_test(NAME FaultInjection.Quick COMMAND bash ${PROJECT_SOURCE_DIR}/scripts/check/fault_injection.sh)
  set_tests_properties(FaultInjection.Quick PROPERTIES
    ENVIRONMENT "BIN=$<TARGET_FILE:meshsimp>;RANGES=$<TARGET_FILE:h5_raw_ranges>;INPUT=${PROJECT_SOURCE_DIR}/tests/data/fandisk.off;KILLS=4;SEAM_KILLS=3;FLIPS=3;BITFLIPS=40"
    TIMEOUT 900)
endif()

if(MESHSIMP_FUZZ)
  file(GLOB fuzz_sources CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/fuzz/*_fuzzer.cpp)
  foreach(src ${fuzz_sources})
    get_filename_component(name ${src} NAME_WE)
    add_executable(${name} ${src})
    target_link_libraries(${name} PRIVATE meshsimp_local_simplify meshsimp_mesh_io)
    target_link_options(${name} PRIVATE -fsanitize=fuzzer)
  endforeach()
endif()
