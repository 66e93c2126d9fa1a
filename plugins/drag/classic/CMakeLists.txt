# The "classic_drag" plugin: gidaspow, gidaspow_blend, ergun, wen_yu, di_felice.
# The model headers are also an INTERFACE target so the physics tests can use the classes directly.
add_library(hsdpm_drag_classic_models INTERFACE)
target_include_directories(hsdpm_drag_classic_models INTERFACE "${CMAKE_CURRENT_SOURCE_DIR}/../..")
target_link_libraries(hsdpm_drag_classic_models INTERFACE hsdpm::sdk)

hsdpm_add_plugin(hsdpm_drag_classic SOURCES classic_drag.cpp)
target_link_libraries(hsdpm_drag_classic PRIVATE hsdpm_drag_classic_models)
