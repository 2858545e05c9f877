// What siloflowd reads whole at start-up: its TLS key and certificate, the web view's Chart.js.
#pragma once

#include <fstream>
#include <iterator>
#include <stdexcept>
#include <string>

namespace siloflow::server {

// The file's bytes; throws std::runtime_error "cannot read WHAT PATH" when it cannot be opened.
inline std::string file_contents(const std::string& path, const std::string& what) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error("cannot read " + what + " " + path);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

}  // namespace siloflow::server
