# The web view (singularis bridge serves it at http://ADDRESS:PORT/): src/*.js bundled with esbuild
# into share/singularis/web/app.js beside index.html, in the build tree and the installed tree.
# The npm packages (three, urdf-loader, the Foxglove readers, @mcap/core, esbuild) are installed
# by tools/setup.sh (npm ci --prefix components/bridge/web); nothing is fetched at run time.
set(_web_out ${PROJECT_BINARY_DIR}/share/singularis/web)
set(_esbuild ${CMAKE_CURRENT_SOURCE_DIR}/node_modules/.bin/esbuild)
file(GLOB _web_src CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.js)
if(EXISTS ${_esbuild})
  add_custom_command(
    OUTPUT ${_web_out}/app.js ${_web_out}/index.html
    COMMAND ${_esbuild} ${CMAKE_CURRENT_SOURCE_DIR}/src/main.js --bundle --minify --format=iife --target=es2020
            --platform=browser --outfile=${_web_out}/app.js --log-level=warning
    COMMAND ${CMAKE_COMMAND} -E copy ${CMAKE_CURRENT_SOURCE_DIR}/index.html ${_web_out}/index.html
    DEPENDS ${_web_src} ${CMAKE_CURRENT_SOURCE_DIR}/index.html ${CMAKE_CURRENT_SOURCE_DIR}/package-lock.json
    WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}
    COMMENT "Bundling the web view (esbuild): share/singularis/web/app.js")
  add_custom_target(singularis_web_view ALL DEPENDS ${_web_out}/app.js ${_web_out}/index.html)
  install(FILES ${_web_out}/app.js ${_web_out}/index.html DESTINATION share/singularis/web)
else()
  message(WARNING "components/bridge/web/node_modules is missing (tools/setup.sh installs it): the web view is "
                  "not built; singularis bridge answers / with 404 and the test bridge.browser fails")
endif()

# The Foxglove layout (3D arm, error, torque, regions, controller, a switch button): docs/foxglove.md.
install(FILES ${CMAKE_CURRENT_SOURCE_DIR}/../foxglove-layout.json DESTINATION share/singularis/foxglove)
