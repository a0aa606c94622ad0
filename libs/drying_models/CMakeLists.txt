# The registration of the drying models and transfer correlations (drying_models.hpp),
# header-only and standard-library-only: drying-node builds its models from it, and the
# config schema (libs/runconfig) reads the names and parameter blocks, linking nothing of
# drying-node (issue 19; test libs.link_no_node_target).
add_library(wurster_drying_models INTERFACE)
target_include_directories(wurster_drying_models INTERFACE include)
