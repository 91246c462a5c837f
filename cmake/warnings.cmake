# Warnings are errors everywhere; every target of ours links phalanx_warnings.
add_library(phalanx_warnings INTERFACE)
target_compile_options(phalanx_warnings INTERFACE
  -Wall -Wextra -Wpedantic -Wconversion -Wsign-conversion -Wdouble-promotion
  -Wshadow -Wnon-virtual-dtor -Wold-style-cast -Wcast-align -Wnull-dereference
  -Werror)
