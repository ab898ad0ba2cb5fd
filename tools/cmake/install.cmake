# cmake --install: the program, the libraries a component is built against, the shipped plugin,
# their headers, the IDL, and the data (robots, scenarios, profiles, schema, deployments), under
# one prefix, with a CMake package so that a component can be built out of tree:
#
#   <prefix>/bin/singularis
#   <prefix>/bin/singularis-plugin-manifest  writes a plugin's manifest (exported: singularis::plugin_manifest)
#   <prefix>/lib/libsingularis_framework.so, libsingularis_idl.so, libsingularis_robot_msgs.so,
#                libsingularis_components.so (the plugin, found beside the framework) and its
#                manifest libsingularis_components.so.manifest.json
#   <prefix>/lib/singularis/plugins/ plugins installed later by singularis_install_plugin (found by name)
#   <prefix>/lib/cmake/singularis/  singularisConfig.cmake: targets singularis::framework,
#                singularis::idl, singularis::robot_msgs; SINGULARIS_IDL_DIR, SINGULARIS_PLUGIN_DIR;
#                singularis_add_idl_types, singularis_install_plugin
#   <prefix>/include/singularis/...
#   <prefix>/share/singularis/idl/   the framework's IDL (Common.idl, ...); robot/: the robot types'
#   <prefix>/share/singularis/deploy/ robots, scenarios, profiles, schema and the deployments
#
# Nothing installed refers to the source or build tree: programs find share/singularis beside
# their bin/ or lib/ (singularis::dataDirectory()) and their libraries through RUNPATH $ORIGIN/../lib.
include(CMakePackageConfigHelpers)

install(TARGETS singularis RUNTIME DESTINATION bin)
install(TARGETS singularis_framework EXPORT singularisTargets LIBRARY DESTINATION lib)
singularis_install_idl_types(singularis_idl EXPORT singularisTargets)
singularis_install_idl_types(singularis_robot_msgs EXPORT singularisTargets)
install(TARGETS singularis_components LIBRARY DESTINATION lib)
singularis_install_plugin_manifest(singularis_components lib)
install(TARGETS singularis_plugin_manifest EXPORT singularisTargets RUNTIME DESTINATION bin)

install(DIRECTORY ${PROJECT_SOURCE_DIR}/components/framework/include/ DESTINATION include)
install(DIRECTORY ${PROJECT_SOURCE_DIR}/idl/include/ DESTINATION include)
install(DIRECTORY ${PROJECT_SOURCE_DIR}/components/robot/idl/include/ DESTINATION include)

file(GLOB singularis_framework_idl ${PROJECT_SOURCE_DIR}/idl/*.idl)
file(GLOB singularis_robot_idl ${PROJECT_SOURCE_DIR}/components/robot/idl/*.idl)
install(FILES ${singularis_framework_idl} DESTINATION share/singularis/idl)
install(FILES ${singularis_robot_idl} DESTINATION share/singularis/idl/robot)
install(DIRECTORY ${PROJECT_SOURCE_DIR}/deploy/ DESTINATION share/singularis/deploy)

install(EXPORT singularisTargets NAMESPACE singularis:: DESTINATION lib/cmake/singularis)
set(SINGULARIS_INSTALL_IDL_DIR share/singularis/idl)
set(SINGULARIS_INSTALL_DATA_DIR share/singularis)
set(SINGULARIS_INSTALL_PLUGIN_DIR lib/singularis/plugins)
install(DIRECTORY DESTINATION ${SINGULARIS_INSTALL_PLUGIN_DIR})
configure_package_config_file(${CMAKE_CURRENT_LIST_DIR}/singularisConfig.cmake.in
  ${PROJECT_BINARY_DIR}/singularisConfig.cmake
  INSTALL_DESTINATION lib/cmake/singularis
  PATH_VARS SINGULARIS_INSTALL_IDL_DIR SINGULARIS_INSTALL_DATA_DIR SINGULARIS_INSTALL_PLUGIN_DIR)
write_basic_package_version_file(${PROJECT_BINARY_DIR}/singularisConfigVersion.cmake
  VERSION ${PROJECT_VERSION} COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/singularisConfig.cmake ${PROJECT_BINARY_DIR}/singularisConfigVersion.cmake
              ${PROJECT_SOURCE_DIR}/idl/SingularisIdl.cmake
              ${PROJECT_SOURCE_DIR}/components/framework/SingularisPlugin.cmake
        DESTINATION lib/cmake/singularis)
