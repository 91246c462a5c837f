# The web dashboard (issue 13, host only): `phalanx ui`.
#   phalanx_ui_core  the gate (Host/Origin/token) and the messages, pure
#   phalanx_ui       the bus session, the civetweb server, the embedded page
# The page (web/) is plain JS with uPlot from npm: `npm ci` from
# web/package-lock.json once into the build directory (npm's cache makes a
# second build free), then web/* and uPlot's dist files are embedded into
# ui_assets.cpp. No fetch at run time; no bundle committed.
# Debian 12's civetweb CMake package names /usr/bin/civetweb (not shipped by
# libcivetweb-dev) and fails to load: the header and library directly instead.
find_path(CIVETWEB_INCLUDE_DIR civetweb.h)
find_library(CIVETWEB_LIBRARY civetweb)
if(NOT CIVETWEB_INCLUDE_DIR OR NOT CIVETWEB_LIBRARY)
  message(FATAL_ERROR "phalanx ui: civetweb not found (apt-get install libcivetweb-dev; toolchain/install-deps.sh)")
endif()
add_library(phalanx_civetweb INTERFACE)
target_include_directories(phalanx_civetweb SYSTEM INTERFACE ${CIVETWEB_INCLUDE_DIR})
target_link_libraries(phalanx_civetweb INTERFACE ${CIVETWEB_LIBRARY})

add_library(phalanx_ui_core STATIC ui_security.cpp ui_messages.cpp hand_session.cpp)
target_include_directories(phalanx_ui_core PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(phalanx_ui_core PUBLIC phalanx_bridge phalanx_host_lib nlohmann_json::nlohmann_json
  PRIVATE phalanx_warnings)

set(ui_web_src ${CMAKE_CURRENT_SOURCE_DIR}/web)
set(ui_web_build ${CMAKE_CURRENT_BINARY_DIR}/web)
set(ui_uplot_dir ${ui_web_build}/node_modules/uplot/dist)
find_program(PHALANX_NPM npm)
if(PHALANX_NPM)
  add_custom_command(
    OUTPUT ${ui_uplot_dir}/uPlot.iife.min.js ${ui_uplot_dir}/uPlot.min.css
    COMMAND ${CMAKE_COMMAND} -E make_directory ${ui_web_build}
    COMMAND ${CMAKE_COMMAND} -E copy ${ui_web_src}/package.json ${ui_web_src}/package-lock.json ${ui_web_build}
    COMMAND ${PHALANX_NPM} ci --prefix ${ui_web_build} --no-audit --no-fund --prefer-offline --loglevel=error
    COMMAND ${CMAKE_COMMAND} -E touch ${ui_uplot_dir}/uPlot.iife.min.js ${ui_uplot_dir}/uPlot.min.css
    DEPENDS ${ui_web_src}/package.json ${ui_web_src}/package-lock.json
    COMMENT "phalanx ui: npm ci (uPlot, pinned by host_tools/ui/web/package-lock.json)"
    VERBATIM)
else()
  add_custom_command(
    OUTPUT ${ui_uplot_dir}/uPlot.iife.min.js ${ui_uplot_dir}/uPlot.min.css
    COMMAND ${CMAKE_COMMAND} -E echo
      "phalanx ui: npm is not installed: the dashboard's page needs uPlot from npm (apt-get install npm)"
    COMMAND ${CMAKE_COMMAND} -E false
    VERBATIM)
endif()

set(ui_assets
  "/index.html|html|${ui_web_src}/index.html"
  "/app.js|js|${ui_web_src}/app.js"
  "/style.css|css|${ui_web_src}/style.css"
  "/uPlot.iife.min.js|js|${ui_uplot_dir}/uPlot.iife.min.js"
  "/uPlot.min.css|css|${ui_uplot_dir}/uPlot.min.css")
set(ui_asset_files ${ui_web_src}/index.html ${ui_web_src}/app.js ${ui_web_src}/style.css
  ${ui_uplot_dir}/uPlot.iife.min.js ${ui_uplot_dir}/uPlot.min.css)
string(REPLACE ";" "@" ui_assets_arg "${ui_assets}")
add_custom_command(
  OUTPUT ${CMAKE_CURRENT_BINARY_DIR}/ui_assets.cpp
  COMMAND ${CMAKE_COMMAND} "-DASSETS=${ui_assets_arg}" -DOUT=${CMAKE_CURRENT_BINARY_DIR}/ui_assets.cpp
    -P ${CMAKE_CURRENT_SOURCE_DIR}/embed_assets.cmake
  DEPENDS ${ui_asset_files} ${CMAKE_CURRENT_SOURCE_DIR}/embed_assets.cmake
  COMMENT "phalanx ui: embedding the page"
  VERBATIM)

add_library(phalanx_ui STATIC ui_server.cpp ${CMAKE_CURRENT_BINARY_DIR}/ui_assets.cpp)
target_link_libraries(phalanx_ui PUBLIC phalanx_ui_core phalanx_civetweb PRIVATE phalanx_warnings)
