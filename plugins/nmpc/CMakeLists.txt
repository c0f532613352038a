osprey_add_plugin(nmpc SOURCES nmpc.cpp goal_problem.cpp plan_sampling.cpp)
