# A C program built against an installed hfdraco with find_package (tests/capi/test_install_capi.sh).
cmake_minimum_required(VERSION 3.25)
project(hfdraco_c_consumer LANGUAGES C CXX)
find_package(hfdraco REQUIRED)
add_executable(consumer consumer.c)
target_link_libraries(consumer PRIVATE hfdraco::hfdraco_c)
