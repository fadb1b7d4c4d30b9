#pragma once
// The page's static files (tools/view/web: no build step), read once at
// start, and the HTTP answers of pomnet view: GET / (index.html), GET
// /<file> for a file of that folder, GET /rooms.json (the floor plans);
// anything else 404, a method other than GET/HEAD 405 (read-only).

#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "pomnet/status.hpp"
#include "pomnet/view/ws_server.hpp"

namespace pomnet::view {

// The folder of the page: `given` when not empty; else share/pomnet/web
// beside the executable's bin/ (an install: exe_dir = <prefix>/bin), else the
// source tree's tools/view/web (a build tree). nullopt when none has
// index.html. exe_dir empty: the running executable's folder.
std::optional<std::filesystem::path> find_web_dir(const std::filesystem::path& given,
                                                  std::vector<std::string>* looked_in = nullptr,
                                                  std::filesystem::path exe_dir = {});

class WebFiles {
 public:
  // Reads every regular file of dir (not its subfolders).
  static Result<WebFiles> load(const std::filesystem::path& dir);
  void add(std::string name, std::string content_type, std::string body);
  HttpResponse answer(const std::string& method, const std::string& resource) const;
  std::size_t size() const { return files_.size(); }

 private:
  struct File {
    std::string type, body;
  };
  std::map<std::string, File> files_;
};

}  // namespace pomnet::view
