# The "dns_drag" plugin: koch_hill, beetstra, tenneti, tang.
add_library(hsdpm_drag_dns_models INTERFACE)
target_include_directories(hsdpm_drag_dns_models INTERFACE "${CMAKE_CURRENT_SOURCE_DIR}/../..")
target_link_libraries(hsdpm_drag_dns_models INTERFACE hsdpm::sdk)

hsdpm_add_plugin(hsdpm_drag_dns SOURCES dns_drag.cpp)
target_link_libraries(hsdpm_drag_dns PRIVATE hsdpm_drag_dns_models)
