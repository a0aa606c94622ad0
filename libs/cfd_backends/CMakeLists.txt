# The registration of the gas backends (backend_table.hpp), header-only and
# standard-library-only: cfd-node registers its backends from it, and the config schema
# (libs/runconfig) reads the names and what each backend supports, linking nothing of
# cfd-node (issue 19; test libs.link_no_node_target).
add_library(wurster_cfd_backends INTERFACE)
target_include_directories(wurster_cfd_backends INTERFACE include)
