# A user's project: finds the installed package and links its libraries.
cmake_minimum_required(VERSION 3.25)
project(sqgrasp_install_check LANGUAGES CXX)

find_package(sqgrasp REQUIRED)
add_executable(consumer consumer.cc)
target_link_libraries(consumer PRIVATE sqgrasp::pipeline sqgrasp::fitting sqgrasp::perception)
