# Compiles every installed header of fassmc in one file, with only what the
# package config finds, and links a function of each library (run by
# tests/install/downstream_test.sh against a temporary prefix).
cmake_minimum_required(VERSION 3.22)
project(fassmc_installed_headers LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)

find_package(fassmc REQUIRED)  # every component

# The -inl.h files are the second halves of their headers, included by them.
get_target_property(include_dir fassmc::core INTERFACE_INCLUDE_DIRECTORIES)
file(GLOB_RECURSE headers RELATIVE ${include_dir} ${include_dir}/*.h)
list(FILTER headers EXCLUDE REGEX "-inl\\.h$")
list(SORT headers)
list(LENGTH headers count)
if(count LESS 20)
  message(FATAL_ERROR "only ${count} headers under ${include_dir}")
endif()
set(content "")
foreach(h IN LISTS headers)
  string(APPEND content "#include \"${h}\"\n")
endforeach()
file(WRITE ${PROJECT_BINARY_DIR}/all_headers.h "${content}")

add_executable(installed_headers main.cc)
target_include_directories(installed_headers PRIVATE ${PROJECT_BINARY_DIR})
target_compile_definitions(installed_headers PRIVATE FASSMC_PACKAGE_VERSION="${fassmc_VERSION}")
target_link_libraries(installed_headers PRIVATE fassmc::core fassmc::tuning fassmc::identification)
