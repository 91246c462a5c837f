# The web dashboard (issue 13): the gate and the messages in C++ (gtest),
# the security scenarios over HTTP/WebSocket with node's own modules, and
# the browser scenarios in headless Debian chromium driven by puppeteer-core
# (npm ci from tests/ui/package-lock.json into the build directory, once).
# Both scenario tests start `phalanx ui --bus sim` paced to the wall clock.
if(NOT TARGET phalanx_ui_core)
  return()
endif()
phalanx_add_test(test_ui_core SOURCES test_ui_core.cpp LIBS phalanx_ui_core LABELS ui)

# The benchmark (label "benchmark"): the server's CPU per finger.
# Not in the sanitizer tree, which does not run them (tests/CMakeLists.txt).
if(NOT PHALANX_SANITIZE)
  add_executable(bench_ui bench_ui.cpp)
  target_link_libraries(bench_ui PRIVATE phalanx_ui_core benchmark::benchmark phalanx_warnings)
  target_include_directories(bench_ui PRIVATE ${PROJECT_SOURCE_DIR})
  add_test(NAME bench_ui COMMAND bench_ui --benchmark_min_time=0.2 --benchmark_counters_tabular=true)
  set_tests_properties(bench_ui PROPERTIES LABELS benchmark)
endif()

# The scenario tests run a real-time paced hand and a browser: not under the
# sanitizers (the host preset runs them; ASan's slowdown would only test the pacing).
if(PHALANX_SANITIZE)
  return()
endif()
find_program(PHALANX_NODE node)
find_program(PHALANX_NPM npm)
if(NOT PHALANX_NODE)
  message(STATUS "phalanx ui tests: node not found: ui.security and ui.browser are not registered (apt-get install nodejs)")
  return()
endif()
set(ui_test_out ${CMAKE_CURRENT_BINARY_DIR}/out)
add_test(NAME ui.security
  COMMAND ${PHALANX_NODE} ${CMAKE_CURRENT_SOURCE_DIR}/security.mjs $<TARGET_FILE:phalanx> ${ui_test_out}/security)
set_tests_properties(ui.security PROPERTIES LABELS ui TIMEOUT 60)

set(ui_node_dir ${CMAKE_CURRENT_BINARY_DIR}/node)
if(PHALANX_NPM)
  add_custom_command(
    OUTPUT ${ui_node_dir}/node_modules/puppeteer-core/package.json
    COMMAND ${CMAKE_COMMAND} -E make_directory ${ui_node_dir}
    COMMAND ${CMAKE_COMMAND} -E copy ${CMAKE_CURRENT_SOURCE_DIR}/package.json
            ${CMAKE_CURRENT_SOURCE_DIR}/package-lock.json ${ui_node_dir}
    COMMAND ${PHALANX_NPM} ci --prefix ${ui_node_dir} --no-audit --no-fund --prefer-offline --loglevel=error
    COMMAND ${CMAKE_COMMAND} -E touch ${ui_node_dir}/node_modules/puppeteer-core/package.json
    DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/package.json ${CMAKE_CURRENT_SOURCE_DIR}/package-lock.json
    COMMENT "phalanx ui tests: npm ci (puppeteer-core, pinned by tests/ui/package-lock.json)"
    VERBATIM)
  add_custom_target(ui_browser_deps ALL DEPENDS ${ui_node_dir}/node_modules/puppeteer-core/package.json)
else()
  message(STATUS "phalanx ui tests: npm not found: ui.browser will skip (no puppeteer-core)")
endif()
# Exit 77 = skipped, with the reason printed (no /usr/bin/chromium, no puppeteer-core).
add_test(NAME ui.browser
  COMMAND ${PHALANX_NODE} ${CMAKE_CURRENT_SOURCE_DIR}/browser.mjs $<TARGET_FILE:phalanx> ${ui_test_out}/browser
          ${ui_node_dir})
set_tests_properties(ui.browser PROPERTIES LABELS ui TIMEOUT 180 SKIP_RETURN_CODE 77)
# Both pace a simulated hand to the wall clock and measure latencies: one at a time.
set_tests_properties(ui.security ui.browser PROPERTIES RESOURCE_LOCK ui_realtime)
# The browser test alone: it failed once in 3 runs here while vm.boot and two
# builds shared the 2 cores (load ~7), and passed alone (37 s).
set_tests_properties(ui.browser PROPERTIES RUN_SERIAL TRUE)
