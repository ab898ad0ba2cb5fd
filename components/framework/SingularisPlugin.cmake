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
#
# singularis_plugin_manifest(<plugin target>) writes the library's manifest,
# <library>.manifest.json, beside it each time it is linked: singularis-plugin-manifest loads the
# fresh library once, in the build tree, reads what its registration declares and the SHA-256 of
# its bytes (components/framework/include/singularis/framework/plugin_manifest.hpp). singularis
# describes and validates a plugin from its manifest without running it, and loads only a library
# whose bytes have the manifest's digest. singularis_install_plugin calls it, and installs the
# manifest beside the library with the digest of the installed bytes (the installation rewrites
# the library's RUNPATH).
include_guard(GLOBAL)

set(SINGULARIS_PLUGIN_DESTINATION lib/singularis/plugins)

# The tool: this build's own (inside the Singularis tree), else the installed one (find_package).
function(_singularis_manifest_tool out)
  if(TARGET singularis_plugin_manifest)
    set(${out} singularis_plugin_manifest PARENT_SCOPE)
  elseif(TARGET singularis::plugin_manifest)
    set(${out} singularis::plugin_manifest PARENT_SCOPE)
  else()
    message(FATAL_ERROR "singularis_plugin_manifest: no singularis-plugin-manifest (find_package(singularis) first)")
  endif()
endfunction()

function(singularis_plugin_manifest target)
  if(NOT TARGET ${target})
    message(FATAL_ERROR "singularis_plugin_manifest(${target}): no such target")
  endif()
  get_target_property(done ${target} SINGULARIS_PLUGIN_MANIFEST)
  if(done)
    return()
  endif()
  _singularis_manifest_tool(tool)
  add_custom_command(TARGET ${target} POST_BUILD
    COMMAND ${tool} $<TARGET_FILE:${target}>
    COMMENT "Writing the manifest of ${target}"
    VERBATIM)
  if(TARGET singularis_plugin_manifest)
    add_dependencies(${target} singularis_plugin_manifest)
  endif()
  set_target_properties(${target} PROPERTIES SINGULARIS_PLUGIN_MANIFEST ON)
endfunction()

# Installs the manifest of `target` (installed into `destination`) beside it, then writes the
# digest of the installed bytes into it (nothing of the library runs).
function(singularis_install_plugin_manifest target destination)
  _singularis_manifest_tool(tool)
  install(FILES $<TARGET_FILE:${target}>.manifest.json DESTINATION ${destination})
  if(IS_ABSOLUTE "${destination}")
    set(where "${destination}")
  else()
    set(where "\${CMAKE_INSTALL_PREFIX}/${destination}")
  endif()
  install(CODE "
    execute_process(COMMAND \"$<TARGET_FILE:${tool}>\" --rehash \"\$ENV{DESTDIR}${where}/$<TARGET_FILE_NAME:${target}>\"
                    RESULT_VARIABLE singularis_rehash)
    if(singularis_rehash)
      message(FATAL_ERROR \"singularis-plugin-manifest --rehash failed for $<TARGET_FILE_NAME:${target}>\")
    endif()")
endfunction()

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
  singularis_plugin_manifest(${target})
  install(TARGETS ${target} LIBRARY DESTINATION ${arg_DESTINATION})
  singularis_install_plugin_manifest(${target} ${arg_DESTINATION})
  foreach(types IN LISTS arg_TYPES)
    set_target_properties(${types} PROPERTIES INSTALL_RPATH "$ORIGIN;$ORIGIN/../..")
    install(TARGETS ${types} LIBRARY DESTINATION ${arg_DESTINATION})
  endforeach()
endfunction()
