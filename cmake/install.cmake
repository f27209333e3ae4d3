# `cmake --install BUILD --prefix P` puts the three libraries, their headers
# and a CMake package under P:
#   include/fassmc/...            the headers, laid out as in the source tree
#   lib/libfassmc_*.a             fassmc::core, fassmc::tuning, fassmc::identification
#   lib/cmake/fassmc/             fassmcConfig.cmake, its version file, the targets
#   bin/fassmc                    the command line
#   share/doc/fassmc/LICENSE
# The headers are installed by each library's own CMakeLists.txt. The
# libraries stay static, so the package config also finds what they link
# privately (SUNDIALS, NLopt, Threads): a static library passes those on to
# whatever links it.
include(CMakePackageConfigHelpers)

set(FASSMC_INSTALL_CMAKEDIR ${CMAKE_INSTALL_LIBDIR}/cmake/fassmc)

install(TARGETS fassmc_core fassmc_tuning fassmc_identification EXPORT fassmcTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(EXPORT fassmcTargets NAMESPACE fassmc:: DESTINATION ${FASSMC_INSTALL_CMAKEDIR})

configure_package_config_file(${CMAKE_CURRENT_LIST_DIR}/fassmcConfig.cmake.in
  ${PROJECT_BINARY_DIR}/fassmcConfig.cmake INSTALL_DESTINATION ${FASSMC_INSTALL_CMAKEDIR})
# Before 1.0 a minor release may change the interface: 0.1.x satisfies a
# request for 0.1, not one for 0.2 (docs/choices.md).
write_basic_package_version_file(${PROJECT_BINARY_DIR}/fassmcConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/fassmcConfig.cmake ${PROJECT_BINARY_DIR}/fassmcConfigVersion.cmake
  DESTINATION ${FASSMC_INSTALL_CMAKEDIR})

install(TARGETS fassmc RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(FILES ${PROJECT_SOURCE_DIR}/LICENSE DESTINATION ${CMAKE_INSTALL_DOCDIR})
