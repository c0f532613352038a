# A third-party osprey plugin, built out of tree against the installed SDK:
#   cmake -S . -B build -DCMAKE_PREFIX_PATH=<osprey install prefix> && cmake --build build
#   OSPREY_PLUGIN_PATH=build osprey run graph.yaml
cmake_minimum_required(VERSION 3.22)
project(third_party_plugin LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)

find_package(osprey 0.1 REQUIRED)

# osprey_add_plugin() comes with the SDK: it builds libosprey_<name>.so with hidden visibility
# and links osprey::framework (which brings osprey::interfaces).
osprey_add_plugin(tp_scale SOURCES tp_scale.cpp)
target_compile_options(osprey_plugin_tp_scale PRIVATE -Wall -Wextra -Werror)
