# The figure tool (tools/plot_figures.py): exit detection, singular-direction error, smoke draw.
# The script runs itself under /usr/bin/python3 (Debian's numpy and matplotlib) when the python3
# found on PATH lacks them.
add_test(NAME tools.plot_figures COMMAND python3 ${CMAKE_CURRENT_SOURCE_DIR}/test_plot_figures.py)

# The command line: --help of every verb names every option its source reads, --version, exit
# statuses 2 (usage, bad input) and 1 (the work failed), bash completion run by bash (domain 130).
add_test(NAME cli.help COMMAND python3 ${CMAKE_CURRENT_SOURCE_DIR}/test_cli_help.py $<TARGET_FILE:singularis> ${PROJECT_SOURCE_DIR})
set_tests_properties(cli.help PROPERTIES TIMEOUT 300)

# Progress lines of deploy, record and replay on a (pseudo-)terminal, none into a pipe or with
# --quiet (domains 131, 132).
add_test(NAME cli.progress COMMAND python3 ${CMAKE_CURRENT_SOURCE_DIR}/test_progress.py $<TARGET_FILE:singularis> ${PROJECT_SOURCE_DIR}/deploy)
set_tests_properties(cli.progress PROPERTIES TIMEOUT 600)

# CLI habits and installed deployments by name: --overwrite, deployments by name and copied
# elsewhere, describe with no plugin, SINGULARIS_DOMAIN_ID, param get, replay without readers and
# in a loop, --duration in realtime (tests/tools/test_cli_habits.py). DDS domains 157, 158, 159.
set(_domain 157)
foreach(_mode files live duration)
  add_test(NAME cli.habits_${_mode}
           COMMAND python3 ${CMAKE_CURRENT_SOURCE_DIR}/test_cli_habits.py $<TARGET_FILE:singularis> ${PROJECT_SOURCE_DIR}
                   $<TARGET_FILE_DIR:singularis_test_probe> ${_mode} ${_domain})
  set_tests_properties(cli.habits_${_mode} PROPERTIES TIMEOUT 240)
  math(EXPR _domain "${_domain} + 1")
endforeach()
# Outputs never replace anything but a regular file: every verb that writes a file, given a scratch
# device node (mknod in a temporary directory), a FIFO, a directory, a symlink to the device (domain 169).
add_test(NAME cli.output_files COMMAND python3 ${CMAKE_CURRENT_SOURCE_DIR}/test_output_files.py $<TARGET_FILE:singularis> ${PROJECT_SOURCE_DIR})
set_tests_properties(cli.output_files PROPERTIES TIMEOUT 300)
