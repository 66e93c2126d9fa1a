# Gas-phase solvers on the core staggered grid.
add_subdirectory(implicit_pressure)
