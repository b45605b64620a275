# `cmake --install`: the kernel headers, the C interface (maif_c and the sources maif_add_c_model
# compiles per model), maif-codegen where this build has it, and a CMake package:
#   find_package(maif)  ->  maif::kernel, maif::c, maif::codegen (host builds), maif_generate_model(),
#                           maif_add_c_model()
# A cross consumer sets MAIF_CODEGEN_EXECUTABLE to a host install's bin/maif-codegen before
# find_package (maifConfig.cmake then imports that one).
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)
set(maif_cmake_dir ${CMAKE_INSTALL_LIBDIR}/cmake/maif)

install(DIRECTORY ${PROJECT_SOURCE_DIR}/kernel/include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(FILES ${PROJECT_SOURCE_DIR}/kernel/c_abi/maif_c_model.cpp ${PROJECT_SOURCE_DIR}/kernel/c_abi/c_abi_common.hpp
        DESTINATION ${CMAKE_INSTALL_DATADIR}/maif/c_abi)
set(maif_export_targets maif_kernel maif_c)
if(TARGET maif-codegen AND NOT MAIF_HOST_TOOLS_DIR)  # an imported tool is not this tree's to install
  list(APPEND maif_export_targets maif-codegen)
endif()
install(TARGETS ${maif_export_targets} EXPORT maifTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
        RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(EXPORT maifTargets NAMESPACE maif:: DESTINATION ${maif_cmake_dir})
install(FILES ${PROJECT_SOURCE_DIR}/kernel/cmake/MaifModel.cmake DESTINATION ${maif_cmake_dir})
configure_package_config_file(${PROJECT_SOURCE_DIR}/kernel/cmake/maifConfig.cmake.in
  ${PROJECT_BINARY_DIR}/maifConfig.cmake INSTALL_DESTINATION ${maif_cmake_dir}
  PATH_VARS CMAKE_INSTALL_DATADIR)
write_basic_package_version_file(${PROJECT_BINARY_DIR}/maifConfigVersion.cmake COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/maifConfig.cmake ${PROJECT_BINARY_DIR}/maifConfigVersion.cmake
        DESTINATION ${maif_cmake_dir})
