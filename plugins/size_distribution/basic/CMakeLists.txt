# The "basic_size_distributions" plugin: uniform, lognormal, normal, rosin_rammler, table, mixture.
# The model headers are also an INTERFACE target so the physics tests can use the classes directly.
add_library(hsdpm_size_distribution_basic_models INTERFACE)
target_include_directories(hsdpm_size_distribution_basic_models INTERFACE
                           "${CMAKE_CURRENT_SOURCE_DIR}/../..")
target_link_libraries(hsdpm_size_distribution_basic_models INTERFACE hsdpm::sdk)

hsdpm_add_plugin(hsdpm_size_distribution_basic SOURCES basic_size_distributions.cpp)
target_link_libraries(hsdpm_size_distribution_basic PRIVATE hsdpm_size_distribution_basic_models)
