// inputs.json: what a result set was made from, for the report and for whoever reruns it.
#include <fmt/format.h>

#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "gerosim/core/atomic_file.hpp"
#include "gerosim/core/sha256.hpp"
#include "gerosim/core/version.hpp"
#include "gerosim/report/html_report.hpp"

namespace gerosim::report {

namespace {
constexpr std::uintmax_t max_text_bytes = 256 * 1024;

nlohmann::json describe(const std::string& role, const std::filesystem::path& path) {
  nlohmann::json j = {{"role", role}, {"path", path.string()}};
  std::error_code ec;
  const auto bytes = std::filesystem::file_size(path, ec);
  if (ec) return j;
  j["bytes"] = bytes;
  j["sha256"] = sha256_file(path);
  if (path.extension() == ".toml" && bytes <= max_text_bytes) {
    std::ifstream in(path, std::ios::binary);
    std::ostringstream text;
    text << in.rdbuf();
    j["text"] = text.str();
  }
  return j;
}
}  // namespace

void write_inputs_json(const std::filesystem::path& folder, const std::string& command,
                       const std::vector<std::pair<std::string, std::filesystem::path>>& files,
                       const std::vector<std::string>& settings, const std::string& table_header_json) {
  nlohmann::json j = {{"command", command}, {"gerosim_version", std::string(version())}, {"files", nlohmann::json::array()}};
  for (const auto& [role, path] : files)
    if (!path.empty()) j["files"].push_back(describe(role, path));
  j["settings"] = settings;
  if (!table_header_json.empty()) {
    const auto header = nlohmann::json::parse(table_header_json, nullptr, false);
    if (header.is_object() && header.contains("provenance")) j["table_provenance"] = header["provenance"];
  }
  // Invalid UTF-8 in a file's text is replaced, not thrown on: the record must always be written.
  write_file_atomically(folder / "inputs.json", j.dump(2, ' ', false, nlohmann::json::error_handler_t::replace) + "\n");
}

}  // namespace gerosim::report
