osprey_add_plugin(stagewise_newton SOURCES stagewise_newton.cpp box_qp.cpp kernels.cpp)
