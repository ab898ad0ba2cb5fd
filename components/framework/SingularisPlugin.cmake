# singularis_install_plugin: installs a component library (a plugin built with SINGULARIS_PLUGIN)
# where singularis finds it by name, <prefix>/lib/singularis/plugins, with the topic-types
# libraries it brings (singularis_add_idl_types), as a package built out of tree against an
# installed Singularis does (find_package(singularis)):
#
#   singularis_install_plugin(<plugin target>
#     [TYPES <types target> ...]   # its own types libraries, installed beside it
#     [DESTINATION <dir>])         # default: ${SINGULARIS_PLUGIN_DESTINATION} = lib/singularis/plugins
#
# Installed with `cmake --install BUILD --prefix P`: with P the Singularis prefix, <plugin
# library="NAME"/> and singularis describe find it with no path; with another P, add
# P/lib/singularis/plugins to SINGULARIS_PLUGIN_PATH. The plugin finds its types libraries beside
# itself (RUNPATH $ORIGIN) and the framework's in the prefix's lib/ ($ORIGIN/../..); nothing
# installed names the build tree. SINGULARIS_PLUGIN_DIR (from find_package) is the absolute
# plugin directory of the Singularis installation that was found.
include_guard(GLOBAL)

set(SINGULARIS_PLUGIN_DESTINATION lib/singularis/plugins)

function(singularis_install_plugin target)
  cmake_parse_arguments(PARSE_ARGV 1 arg "" "DESTINATION" "TYPES")
  if(arg_UNPARSED_ARGUMENTS)
    message(FATAL_ERROR "singularis_install_plugin(${target}): unknown arguments ${arg_UNPARSED_ARGUMENTS}")
  endif()
  if(NOT TARGET ${target})
    message(FATAL_ERROR "singularis_install_plugin(${target}): no such target")
  endif()
  if(NOT arg_DESTINATION)
    set(arg_DESTINATION ${SINGULARIS_PLUGIN_DESTINATION})
  endif()
  # lib<name>.so, as <plugin library="name"/> looks for it.
  set_target_properties(${target} PROPERTIES PREFIX "lib" INSTALL_RPATH "$ORIGIN;$ORIGIN/../..")
  install(TARGETS ${target} LIBRARY DESTINATION ${arg_DESTINATION})
  foreach(types IN LISTS arg_TYPES)
    set_target_properties(${types} PROPERTIES INSTALL_RPATH "$ORIGIN;$ORIGIN/../..")
    install(TARGETS ${types} LIBRARY DESTINATION ${arg_DESTINATION})
  endforeach()
endfunction()
