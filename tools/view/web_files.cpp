#include "pomnet/view/web_files.hpp"

#include <unistd.h>

#include <fstream>
#include <sstream>

#ifndef POMNET_VIEW_WEB_SOURCE_DIR
#define POMNET_VIEW_WEB_SOURCE_DIR ""
#endif

namespace pomnet::view {
namespace fs = std::filesystem;

namespace {

std::string content_type(const std::string& name) {
  const auto ext = fs::path(name).extension().string();
  if (ext == ".html") return "text/html; charset=utf-8";
  if (ext == ".js" || ext == ".mjs") return "text/javascript; charset=utf-8";
  if (ext == ".css") return "text/css; charset=utf-8";
  if (ext == ".json") return "application/json";
  if (ext == ".svg") return "image/svg+xml";
  if (ext == ".png") return "image/png";
  if (ext == ".ico") return "image/x-icon";
  return "application/octet-stream";
}

fs::path executable_dir() {
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  return ec ? fs::path() : exe.parent_path();
}

}  // namespace

std::optional<fs::path> find_web_dir(const fs::path& given, std::vector<std::string>* looked_in,
                                     fs::path exe_dir) {
  std::vector<fs::path> candidates;
  if (!given.empty()) {
    candidates.push_back(given);
  } else {
    const fs::path bin = exe_dir.empty() ? executable_dir() : exe_dir;
    if (!bin.empty()) candidates.push_back(bin.parent_path() / "share" / "pomnet" / "web");
    if (std::string(POMNET_VIEW_WEB_SOURCE_DIR).size())
      candidates.emplace_back(POMNET_VIEW_WEB_SOURCE_DIR);
  }
  for (const auto& c : candidates) {
    if (looked_in) looked_in->push_back(c.string());
    std::error_code ec;
    if (fs::is_regular_file(c / "index.html", ec)) return c;
  }
  return std::nullopt;
}

Result<WebFiles> WebFiles::load(const fs::path& dir) {
  WebFiles w;
  std::error_code ec;
  for (const auto& entry : fs::directory_iterator(dir, ec)) {
    if (!entry.is_regular_file()) continue;
    std::ifstream in(entry.path(), std::ios::binary);
    std::stringstream ss;
    ss << in.rdbuf();
    if (!in.good() && !in.eof()) return Status::error(entry.path().string() + ": cannot be read");
    const std::string name = entry.path().filename().string();
    w.add(name, content_type(name), ss.str());
  }
  if (ec) return Status::error(dir.string() + ": " + ec.message());
  return w;
}

void WebFiles::add(std::string name, std::string type, std::string body) {
  files_[std::move(name)] = File{std::move(type), std::move(body)};
}

HttpResponse WebFiles::answer(const std::string& method, const std::string& resource) const {
  if (method != "GET" && method != "HEAD")
    return {405, "text/plain; charset=utf-8", "read-only: GET only\n"};
  std::string path = resource.substr(0, resource.find_first_of("?#"));
  if (path == "/") path = "/index.html";
  const std::string name = path.size() > 1 ? path.substr(1) : std::string();
  const auto it = name.find('/') == std::string::npos ? files_.find(name) : files_.end();
  if (it == files_.end()) return {404, "text/plain; charset=utf-8", "not found: " + path + "\n"};
  HttpResponse r{200, it->second.type, method == "HEAD" ? std::string() : it->second.body};
  return r;
}

}  // namespace pomnet::view
