osprey_add_plugin(gauss_newton SOURCES gauss_newton.cpp parameters.cpp)
