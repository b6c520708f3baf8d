# SPDX-License-Identifier: Apache-2.0
# A program using the installed meshsimp (tests/consumer/run_consumer_test.sh;
# README "Use it from C++").
cmake_minimum_required(VERSION 3.16)
project(simplify_example LANGUAGES CXX)
find_package(meshsimp CONFIG REQUIRED)
add_executable(simplify_example simplify_example.cpp)
target_link_libraries(simplify_example PRIVATE meshsimp::meshsimp)
