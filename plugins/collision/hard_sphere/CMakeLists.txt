# The "hard_sphere_collisions" plugin: wang_mason, walton.
# The model headers are also an INTERFACE target so the physics tests can use the classes directly.
add_library(hsdpm_collision_hard_sphere_models INTERFACE)
target_include_directories(hsdpm_collision_hard_sphere_models INTERFACE
                           "${CMAKE_CURRENT_SOURCE_DIR}/../..")
target_link_libraries(hsdpm_collision_hard_sphere_models INTERFACE hsdpm::sdk)

hsdpm_add_plugin(hsdpm_collision_hard_sphere SOURCES hard_sphere_collisions.cpp)
target_link_libraries(hsdpm_collision_hard_sphere PRIVATE hsdpm_collision_hard_sphere_models)
