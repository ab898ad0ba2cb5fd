# Installable and relocatable: cmake --install into a temporary prefix, moved, run, and a plugin
# built out of tree against it (find_package(singularis)). DDS domain 119.
add_test(NAME install.relocatable_out_of_tree
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/test_install.py ${PROJECT_BINARY_DIR} ${PROJECT_SOURCE_DIR} 119)
set_tests_properties(install.relocatable_out_of_tree PROPERTIES TIMEOUT 600)
