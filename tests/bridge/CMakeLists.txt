# The live bridge (singularis bridge) end to end, with Foxglove's own client packages
# (tools/bridge-check: @foxglove/ws-protocol's FoxgloveClient, @foxglove/omgidl-serialization)
# as the independent client, compared with the recording of the same run (read by
# tools/mcap-check), and raw-socket hostile clients. DDS domains 190..194.
set(_bridge_modes "live 190 300" "reliable 191 300" "errors 192 180" "hostile 194 180")
foreach(_entry ${_bridge_modes})
  separate_arguments(_parts UNIX_COMMAND "${_entry}")
  list(GET _parts 0 _mode)
  list(GET _parts 1 _domain)
  list(GET _parts 2 _timeout)
  add_test(NAME bridge.${_mode}
           COMMAND python3 ${CMAKE_CURRENT_SOURCE_DIR}/test_bridge_cli.py $<TARGET_FILE:singularis>
                   ${PROJECT_SOURCE_DIR}/deploy ${PROJECT_SOURCE_DIR}/tools ${_mode} ${_domain})
  set_tests_properties(bridge.${_mode} PROPERTIES TIMEOUT ${_timeout})
endforeach()

# The bridge and topic list|echo|hz on a DDS-Security domain (--keystore), with and without a
# keystore; bad keystores refused. DDS domains 164, 165. Secure starts are slow and may be made
# again (docs/security.md, Limits): 50-70 s alone on a loaded 2-core machine, 112 s beside other
# tests (ctest -j2); a stalled start made again adds about 15 s.
add_test(NAME bridge.secure
         COMMAND python3 ${CMAKE_CURRENT_SOURCE_DIR}/test_bridge_secure.py $<TARGET_FILE:singularis>
                 ${PROJECT_SOURCE_DIR}/deploy ${PROJECT_SOURCE_DIR}/tools 164)
set_tests_properties(bridge.secure PROPERTIES TIMEOUT 300)

# What Foxglove's app does besides subscribing (tools/bridge-check/foxglove.mjs on FoxgloveClient):
# the robot's ros2msg channels checked against the URDF and `singularis model`, the time,
# clientPublish (a switch, checked in the recording) and parameters capabilities. DDS domain 114.
add_test(NAME bridge.foxglove
         COMMAND python3 ${CMAKE_CURRENT_SOURCE_DIR}/test_bridge_foxglove.py $<TARGET_FILE:singularis>
                 ${PROJECT_SOURCE_DIR}/deploy ${PROJECT_SOURCE_DIR}/tools 114)
set_tests_properties(bridge.foxglove PROPERTIES TIMEOUT 300)

# The web view in Debian's headless Chromium (playwright-core): rendered joint angles against the
# wire, a switch from the page, a replay of the recording; screenshots in build/web-view/.
# DDS domains 115 (live), 116 (replay).
add_test(NAME bridge.browser
         COMMAND python3 ${CMAKE_CURRENT_SOURCE_DIR}/test_bridge_browser.py $<TARGET_FILE:singularis>
                 ${PROJECT_SOURCE_DIR}/deploy ${PROJECT_SOURCE_DIR}/tools 115 ${PROJECT_BINARY_DIR}/web-view)
set_tests_properties(bridge.browser PROPERTIES TIMEOUT 400)

# Reachable under connection exhaustion: 100 idle clients and a slowloris beside a real client
# (issue 22 item 9). DDS domain 117.
add_test(NAME bridge.reachable
         COMMAND python3 ${CMAKE_CURRENT_SOURCE_DIR}/test_bridge_reachable.py $<TARGET_FILE:singularis>
                 ${PROJECT_SOURCE_DIR}/deploy ${PROJECT_SOURCE_DIR}/tools 117)
set_tests_properties(bridge.reachable PROPERTIES TIMEOUT 300)
