// The web view's page (server/web/: index.html, app.js, style.css), compiled into siloflowd so
// that the binary serves the page it was built with and nothing is looked up at run time.
#pragma once

#include <span>
#include <string_view>

namespace siloflow::server {

struct WebAsset {
  std::string_view path;  // under /static/ (index.html is also every page's document)
  std::string_view type;  // its Content-Type
  std::string_view body;
};

std::span<const WebAsset> web_assets();
// Throws std::out_of_range for a name that is not one.
const WebAsset& web_asset(std::string_view path);

}  // namespace siloflow::server
