# Gas-phase solvers on the core staggered grid.
add_subdirectory(common)
add_subdirectory(implicit_pressure)
add_subdirectory(kinsol)
