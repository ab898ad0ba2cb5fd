#include "web_files.hpp"

#include <sys/stat.h>

#include <fstream>
#include <sstream>
#include <stdexcept>

namespace singularis::bridge::detail {

namespace {

bool readFile(const std::string& path, std::string& out) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return false;
  std::ostringstream s;
  s << in.rdbuf();
  out = s.str();
  return true;
}

}  // namespace

WebFiles::WebFiles(const std::string& web_root, const std::string& recording)
    : web_root_(web_root), recording_(recording) {
  if (!recording.empty()) {
    struct stat st {};
    if (::stat(recording.c_str(), &st) != 0 || !S_ISREG(st.st_mode) || !std::ifstream(recording))
      throw std::runtime_error("--recording: '" + recording + "' is not a readable file");
  }
  if (web_root.empty()) return;
  struct Entry {
    const char* path;
    const char* file;
    const char* type;
  };
  for (const Entry& e : {Entry{"/", "index.html", "text/html; charset=utf-8"},
                         Entry{"/app.js", "app.js", "text/javascript; charset=utf-8"}}) {
    websocket::HttpResponse r;
    if (!readFile(web_root + "/" + e.file, r.body)) continue;
    r.content_type = e.type;
    // The page and its script come from here only; it connects back to this server.
    r.headers.push_back({"Content-Security-Policy",
                         "default-src 'self'; connect-src 'self' ws: wss:; img-src 'self' data: blob:; "
                         "style-src 'self' 'unsafe-inline'"});
    files_[e.path] = std::move(r);
  }
  if (files_.count("/app.js") == 0) files_.erase("/");
}

std::optional<websocket::HttpResponse> WebFiles::answer(const websocket::HttpRequest& request) const {
  std::string path = request.target.substr(0, request.target.find_first_of("?#"));
  if (path == "/index.html") path = "/";
  const auto it = files_.find(path);
  if (it != files_.end()) return it->second;
  websocket::HttpResponse r;
  if (path == "/recording.mcap" && !recording_.empty()) {
    r.content_type = "application/octet-stream";
    r.file = recording_;
    return r;
  }
  r.status = 404;
  if (path == "/" || path == "/app.js")
    r.body = "singularis bridge: the web view is not installed (looked in '" +
             (web_root_.empty() ? std::string("<none>") : web_root_) +
             "'; it is built with the program when components/bridge/web/node_modules exists: tools/setup.sh)\n";
  else if (path == "/recording.mcap")
    r.body = "singularis bridge: no recording is served (start the bridge with --recording FILE.mcap)\n";
  else
    r.body = "singularis bridge: no such page; the web view is at /\n";
  return r;
}

}  // namespace singularis::bridge::detail
