# The figure tool (tools/plot_figures.py): exit detection, singular-direction error, smoke draw.
# The script runs itself under /usr/bin/python3 (Debian's numpy and matplotlib) when the python3
# found on PATH lacks them.
add_test(NAME tools.plot_figures COMMAND python3 ${CMAKE_CURRENT_SOURCE_DIR}/test_plot_figures.py)
