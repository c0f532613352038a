# Warning and sanitizer flags for project targets only (third-party headers are SYSTEM includes).
add_library(osprey_compile_options INTERFACE)
target_compile_options(osprey_compile_options INTERFACE
  -Wall -Wextra -Wpedantic -Wshadow -Wnon-virtual-dtor -Wold-style-cast -Wcast-align
  -Woverloaded-virtual -Wnull-dereference -Wimplicit-fallthrough)
# GCC 12 reports false -Wrestrict positives inside libstdc++'s std::string concatenation at -O2+
# (GCC bug 105651); it is not a warning about project code.
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU" AND CMAKE_CXX_COMPILER_VERSION VERSION_LESS 13)
  target_compile_options(osprey_compile_options INTERFACE -Wno-restrict)
endif()
if(OSPREY_WERROR)
  target_compile_options(osprey_compile_options INTERFACE -Werror)
endif()
if(OSPREY_SANITIZE)
  target_compile_options(osprey_compile_options INTERFACE
    -fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  target_link_options(osprey_compile_options INTERFACE -fsanitize=address,undefined)
  # ASan instrumentation makes GCC 12 report -Wmaybe-uninitialized inside libstdc++ (std::regex,
  # std::function) that the same code does not produce without it; keep -Werror meaningful.
  # (clang has no such warning, and refuses the option.)
  if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
    target_compile_options(osprey_compile_options INTERFACE -Wno-maybe-uninitialized)
  endif()
endif()
