# siloflowd: gRPC services, job queue and scheduler, worker leases, auth, event fan-out.
find_package(gRPC CONFIG REQUIRED)
find_package(spdlog CONFIG REQUIRED)
find_package(CLI11 CONFIG REQUIRED)
find_package(tomlplusplus CONFIG REQUIRED)
add_library(siloflow_server
  auth.cc
  executor.cc
  read_pool.cc
  service.cc
)
target_link_libraries(siloflow_server PUBLIC siloflow_wire siloflow_storage
  spdlog::spdlog)
siloflow_warnings(siloflow_server)

# The web view (--http): cpp-httplib from Debian (a shared library built with OpenSSL, found by
# pkg-config), the page compiled in from server/web/.
find_package(PkgConfig REQUIRED)
pkg_check_modules(HTTPLIB REQUIRED IMPORTED_TARGET cpp-httplib)
set(web_files index.html app.js style.css)
foreach(f ${web_files})
  set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/web/${f})
endforeach()
file(READ web/index.html SILOFLOW_WEB_INDEX_HTML)
file(READ web/app.js SILOFLOW_WEB_APP_JS)
file(READ web/style.css SILOFLOW_WEB_STYLE_CSS)
configure_file(web_assets.cc.in ${CMAKE_CURRENT_BINARY_DIR}/web_assets.cc @ONLY)
add_library(siloflow_web
  event_hub.cc
  web_view.cc
  ${CMAKE_CURRENT_BINARY_DIR}/web_assets.cc
)
target_link_libraries(siloflow_web PUBLIC siloflow_server siloflow_cli_core PkgConfig::HTTPLIB)
siloflow_warnings(siloflow_web)

add_executable(siloflowd main.cc)
target_link_libraries(siloflowd PRIVATE siloflow_web gRPC::grpc++_reflection CLI11::CLI11
  tomlplusplus::tomlplusplus)
siloflow_warnings(siloflowd)
