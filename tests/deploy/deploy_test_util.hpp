#pragma once
// Helpers shared by the deployment tests: temporary files, site profiles
// rewritten for this host, free ports.
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>
#include <string>

namespace pomnet::deploy_test {

inline std::string read_text(const std::string& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

inline std::string temp_path(const std::string& name) {
  return (std::filesystem::temp_directory_path() / ("pomnet-deploy-" + std::to_string(::getpid()) + "-" + name))
      .string();
}

inline std::string write_temp(const std::string& name, const std::string& text) {
  const std::string path = temp_path(name);
  std::ofstream(path) << text;
  return path;
}

// The example site's addresses (192.168.10.x) become 127.0.0.1, and the
// discovery server ports 11811/11812 become port/port+1, so the deploy
// profiles run unchanged otherwise on this one host.
inline std::string profile_for_this_host(const std::string& source_path, int ds_port = 11811) {
  std::string text = read_text(source_path);
  text = std::regex_replace(text, std::regex(R"(192\.168\.10\.[0-9]+)"), "127.0.0.1");
  text = std::regex_replace(text, std::regex("<port>11811</port>"), "<port>" + std::to_string(ds_port) + "</port>");
  text = std::regex_replace(text, std::regex("<port>11812</port>"),
                            "<port>" + std::to_string(ds_port + 1) + "</port>");
  return text;
}

}  // namespace pomnet::deploy_test
