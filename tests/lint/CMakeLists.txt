# Lint: clang-format over every tracked C++ file, clang-tidy over the
# libraries' sources and one TU instantiating all of control/ with both
# scalars (tidy on every test TU would cost 15 s each for little gain).
add_library(phalanx_lint_control OBJECT control_instantiations.cpp)
target_link_libraries(phalanx_lint_control PRIVATE phalanx::control phalanx_warnings)

find_program(CLANG_FORMAT clang-format)
find_program(CLANG_TIDY clang-tidy)
if(CLANG_FORMAT)
  add_test(NAME lint.clang_format
    COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/run_clang_format.sh ${CLANG_FORMAT}
    WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
  set_tests_properties(lint.clang_format PROPERTIES LABELS lint)
endif()
if(CLANG_TIDY AND NOT PHALANX_SANITIZE)
  add_test(NAME lint.clang_tidy
    COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/run_clang_tidy.sh ${CLANG_TIDY} ${PROJECT_BINARY_DIR}
    WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
  set_tests_properties(lint.clang_tidy PROPERTIES LABELS lint TIMEOUT 1500)
endif()
