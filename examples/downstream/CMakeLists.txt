# A project of its own that uses an installed fassmc: it finds the package,
# builds a controller of its own against fassmc's controller interface and
# simulates the paper's scenario with it.
#   cmake --install build --prefix "$HOME/fassmc"
#   cmake -S examples/downstream -B build-downstream -G Ninja -DCMAKE_PREFIX_PATH="$HOME/fassmc"
#   cmake --build build-downstream && build-downstream/paper_pd
cmake_minimum_required(VERSION 3.22)
project(fassmc_downstream LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

# The core is enough here; fassmc::tuning and fassmc::identification would
# also need Ceres, which the package then finds.
find_package(fassmc 0.1 REQUIRED COMPONENTS core)

add_executable(paper_pd paper_pd.cc)
target_link_libraries(paper_pd PRIVATE fassmc::core)
