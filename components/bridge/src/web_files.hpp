// What the bridge serves over plain HTTP on its WebSocket port (private to components/bridge):
// the web view's files, read once at start from BridgeOptions::web_root (index.html, app.js: a
// fixed list, nothing else of the directory is reachable), and the recording given with
// --recording at /recording.mcap (streamed from the file). Any other path is 404.
#pragma once

#include "singularis/websocket/server.hpp"

#include <map>
#include <optional>
#include <string>

namespace singularis::bridge::detail {

class WebFiles {
 public:
  // Throws std::runtime_error when `recording` is given and is not a readable regular file.
  WebFiles(const std::string& web_root, const std::string& recording);
  std::optional<websocket::HttpResponse> answer(const websocket::HttpRequest& request) const;
  bool hasPage() const { return files_.count("/") > 0; }

 private:
  std::map<std::string, websocket::HttpResponse> files_;  // by path
  std::string web_root_, recording_;
};

}  // namespace singularis::bridge::detail
