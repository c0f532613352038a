osprey_add_plugin(gauss_newton SOURCES gauss_newton.cpp parameters.cpp)
# The normal equations' dense products (J_k^T J_k, shooting.hpp) are large enough that Eigen's
# matrix product puts its packing buffers on the heap above the default 128 KiB stack limit: a
# malloc per product, every iteration (the conformance suite's malloc counter found them). A
# larger limit keeps those buffers on the stack; the results are bit-identical.
target_compile_definitions(osprey_plugin_gauss_newton PRIVATE EIGEN_STACK_ALLOCATION_LIMIT=1048576)
