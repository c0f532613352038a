osprey_add_plugin(stagewise_newton SOURCES stagewise_newton.cpp parameters.cpp passes.cpp workspace.cpp box_qp.cpp
                  kernels.cpp)
