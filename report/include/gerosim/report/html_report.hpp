#pragma once
// One HTML page per result set: what went in (inputs.json), how far to trust it (the validity
// notes), the key figures, small tables, and every SVG plot inline as a data URI, so that the
// file can be mailed or archived alone. docs/report.md.
#include <filesystem>
#include <string>
#include <utility>
#include <vector>

namespace gerosim::report {

/// The page for the files in `folder` (a gerosim-solve run, sweep, map or ripple, a stack-up or
/// an optimisation): it reads summary.json, sweep.json, map.json, optimisation.json,
/// ripple_sensor.json and inputs.json where present, every *.svg, and the CSV files (small ones
/// as tables). `title` heads it.
std::string html_report(const std::filesystem::path& folder, const std::string& title);

/// html_report into folder/report.html (atomically: it joins a ResultSet that is open there).
void write_html_report(const std::filesystem::path& folder, const std::string& title);

/// inputs.json: the command that made the set and each input file (role, path, bytes,
/// SHA-256, and the text of TOML files up to 256 KB), plus the KEY=VALUE settings given over
/// them; the report's "Inputs" section.
void write_inputs_json(const std::filesystem::path& folder, const std::string& command,
                       const std::vector<std::pair<std::string, std::filesystem::path>>& files,
                       const std::vector<std::string>& settings = {}, const std::string& table_header_json = "");

}  // namespace gerosim::report
