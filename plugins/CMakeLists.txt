# Built-in closure plugins. The core never links them: they are found and loaded at run time exactly
# like a third-party plugin.
add_subdirectory(drag)
add_subdirectory(collision)
add_subdirectory(size_distribution)
add_subdirectory(testing)
add_subdirectory(gas_solver)
