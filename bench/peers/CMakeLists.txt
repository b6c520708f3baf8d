# SPDX-License-Identifier: Apache-2.0
# Peer simplifiers for the core engine benchmark (bench/core_bench.sh).
# A separate project: the product never depends on anything here.
#   bench/peers/build.sh   (configures into bench/out/peers-build)
cmake_minimum_required(VERSION 3.16)
project(meshsimp_peers LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

find_package(CGAL REQUIRED)
# Garland-Heckbert policies need Eigen (CGAL::Eigen3_support).
find_package(Eigen3 3.1.0 REQUIRED)
include(CGAL_Eigen3_support)
find_package(OpenMesh CONFIG REQUIRED)
find_package(meshoptimizer CONFIG REQUIRED)

# meshoptimizer has no I/O; it reads/writes through CGAL's polygon-soup I/O
# (keeps every input face, no manifold repair).
add_executable(peer_meshopt peer_meshopt.cpp)
target_link_libraries(peer_meshopt PRIVATE meshoptimizer::meshoptimizer CGAL::CGAL)

add_executable(peer_cgal_gh peer_cgal.cpp)
target_compile_definitions(peer_cgal_gh PRIVATE PEER_CGAL_GH=1)
target_link_libraries(peer_cgal_gh PRIVATE CGAL::CGAL CGAL::Eigen3_support)

add_executable(peer_cgal_lt peer_cgal.cpp)
target_compile_definitions(peer_cgal_lt PRIVATE PEER_CGAL_LT=1)
target_link_libraries(peer_cgal_lt PRIVATE CGAL::CGAL)

add_executable(peer_openmesh peer_openmesh.cpp)
target_compile_definitions(peer_openmesh PRIVATE _USE_MATH_DEFINES)
target_link_libraries(peer_openmesh PRIVATE OpenMeshCore OpenMeshTools)

# peer_info FILE: "file_vertices referenced_vertices faces" (triangles after
# fan triangulation). Used by the harness to count every tool's output the
# same way, whatever the tool itself claims.
add_executable(peer_info peer_info.cpp)
target_link_libraries(peer_info PRIVATE CGAL::CGAL)

# peer_convert IN OUT: same soup in another format (see peer_convert.cpp).
add_executable(peer_convert peer_convert.cpp)
target_link_libraries(peer_convert PRIVATE CGAL::CGAL)
