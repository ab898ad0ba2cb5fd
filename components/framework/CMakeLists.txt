# The DDS component framework: the component API (ports, parameters, lifecycle), plugins, the
# deployment file (schema, parser, validator) and the runtime that owns every DDS entity.
# A shared library, so that plugins and programs share one copy of its registries and types.
find_package(fastcdr REQUIRED)
find_package(fastrtps REQUIRED)
find_package(LibXml2 REQUIRED)
find_package(Threads REQUIRED)
find_package(OpenSSL REQUIRED)

# The deployment schema, embedded so that validation needs no installed file (re-embedded when the
# schema changes: it is a configure dependency).
set(SINGULARIS_DEPLOYMENT_XSD_FILE ${CMAKE_CURRENT_SOURCE_DIR}/../../deploy/schema/deployment.xsd)
file(READ ${SINGULARIS_DEPLOYMENT_XSD_FILE} SINGULARIS_DEPLOYMENT_XSD)
string(FIND "${SINGULARIS_DEPLOYMENT_XSD}" ")singularis_xsd\"" xsd_bad_delimiter)
if(NOT xsd_bad_delimiter EQUAL -1)
  message(FATAL_ERROR "deployment.xsd contains the raw-string delimiter )singularis_xsd\"")
endif()
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS
  ${SINGULARIS_DEPLOYMENT_XSD_FILE} ${CMAKE_CURRENT_SOURCE_DIR}/src/schema_text.cpp.in)
configure_file(src/schema_text.cpp.in ${CMAKE_CURRENT_BINARY_DIR}/schema_text.cpp @ONLY)

add_library(singularis_framework SHARED
  src/component.cpp
  src/parameter.cpp
  src/topic_type.cpp
  src/registry.cpp
  src/plugin_file.cpp
  src/plugin_load.cpp
  src/plugin_manifest.cpp
  src/described_component.cpp
  src/json_reader.cpp
  src/sha256.cpp
  src/diagnostics.cpp
  src/stats.cpp
  src/xml_document.cpp
  src/qos.cpp
  src/deployment.cpp
  src/deployment_read.cpp
  src/deployment_check.cpp
  src/deployment_check_component.cpp
  src/deployment_external.cpp
  src/deployment_guard.cpp
  src/budget.cpp
  src/scheduling.cpp
  src/participant.cpp
  src/type_advertisement.cpp
  src/data_paths.cpp
  src/runtime.cpp
  src/runtime/trust.cpp
  src/runtime/trust_filter.cpp
  src/runtime/discovery.cpp
  src/runtime/instance.cpp
  src/runtime/dds_entities.cpp
  src/runtime/operators.cpp
  src/runtime/switch_groups.cpp
  src/runtime/executor.cpp
  src/runtime/barrier.cpp
  src/runtime/status.cpp
  src/runtime/loader.cpp
  src/runtime/service.cpp
  src/runtime/report.cpp
  src/testing.cpp
  src/parameter_override.cpp
  src/child_process.cpp
  src/supervisor.cpp
  src/shm_cleanup.cpp
  src/atomic_file.cpp
  src/security/policy.cpp
  src/security/openssl.cpp
  src/security/keystore.cpp
  src/security/plugin_signature.cpp
  ${CMAKE_CURRENT_BINARY_DIR}/schema_text.cpp
)
add_library(singularis::framework ALIAS singularis_framework)
target_include_directories(singularis_framework
  PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:include>
  PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
set_target_properties(singularis_framework PROPERTIES EXPORT_NAME framework)
target_link_libraries(singularis_framework
  PUBLIC singularis::idl fastrtps fastcdr
  PRIVATE LibXml2::LibXml2 OpenSSL::Crypto nlohmann_json::nlohmann_json ${CMAKE_DL_LIBS} Threads::Threads)
target_compile_features(singularis_framework PUBLIC cxx_std_17)

# Writes a component library's manifest beside it at build time (SingularisPlugin.cmake,
# singularis_plugin_manifest); installed and exported, for plugins built out of tree.
add_executable(singularis_plugin_manifest tools/plugin_manifest_main.cpp)
add_executable(singularis::plugin_manifest ALIAS singularis_plugin_manifest)
set_target_properties(singularis_plugin_manifest PROPERTIES OUTPUT_NAME singularis-plugin-manifest EXPORT_NAME plugin_manifest)
target_link_libraries(singularis_plugin_manifest PRIVATE singularis_framework)
