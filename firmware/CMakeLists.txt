# firmware/: the finger application, board-agnostic.
add_subdirectory(params)
