// Data-driven layer: every meshes/**/NAME.expected.toml names a case and the values it must give,
// each with a tolerance and the independent source of the value.
#include <fmt/format.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <nlohmann/json.hpp>

#include "gerosim/core/toml_section.hpp"
#include "gerosim/geometry/audit.hpp"
#include "gerosim/geometry/case_file.hpp"
#include "gerosim/geometry/table_build.hpp"
#include "gerosim/solver/report.hpp"
#include "gerosim/solver/solver_case.hpp"
#include "gerosim_test_paths.hpp"

namespace fs = std::filesystem;

namespace {

std::vector<fs::path> expectation_files() {
  std::vector<fs::path> files;
  for (const auto& entry : fs::recursive_directory_iterator(gerosim::test::meshes_dir)) {
    const std::string name = entry.path().filename().string();
    if (name.size() > 14 && name.ends_with(".expected.toml")) files.push_back(entry.path());
  }
  std::sort(files.begin(), files.end());
  return files;
}

// Checks every {key, value, tolerance, source} entry of a TOML array against a JSON document.
void check(const toml::array* expectations, const nlohmann::json& result, const std::string& where) {
  ASSERT_NE(expectations, nullptr) << where << ": no expectations";
  for (const auto& node : *expectations) {
    const toml::table& e = *node.as_table();
    const std::string key = e["key"].value_or(std::string());
    const double value = e["value"].value_or(0.0), tolerance = e["tolerance"].value_or(-1.0);
    ASSERT_GE(tolerance, 0) << where << ": " << key << " has no tolerance";
    const nlohmann::json::json_pointer pointer(key);
    ASSERT_TRUE(result.contains(pointer)) << where << ": the result has no " << key;
    EXPECT_NEAR(result.at(pointer).get<double>(), value, tolerance)
        << where << ": " << key << " (expected from: " << e["source"].value_or(std::string("?")) << ")";
  }
}

class ExpectedCase : public testing::TestWithParam<fs::path> {};

TEST_P(ExpectedCase, GivesItsExpectedValues) {
  const fs::path file = GetParam();
  const toml::table spec = gerosim::parse_toml_file(file);
  const fs::path dir = file.parent_path();
  const auto c = gerosim::geometry::load_case(dir / spec["case"].value_or(std::string()));
  const gerosim::geometry::Pump pump(c.design);
  const auto table = gerosim::geometry::build_table(pump, {c.angle_steps, 0, {}});
  const auto audit = nlohmann::json::parse(gerosim::geometry::audit_json(gerosim::geometry::audit_table(table), &pump));
  check(spec["expect"].as_array(), audit, file.filename().string());
  if (const toml::table* solve = spec["solve"].as_table()) {
    const auto operating = gerosim::solver::load_solver_case(dir / (*solve)["operating"].value_or(std::string()));
    const gerosim::solver::GeometryModel model(table);
    for (const auto& node : *(*solve)["point"].as_array()) {
      const toml::table& point = *node.as_table();
      auto op = operating.point;
      op.speed_rpm = point["speed_rpm"].value_or(1000.0);
      if (auto bar = point["delivery_pressure_bar"].value<double>()) op.delivery_pressure_Pa_abs = (1 + *bar) * 1e5, op.load_orifice_area_m2.reset();
      if (auto mm2 = point["load_orifice_mm2"].value<double>()) op.load_orifice_area_m2 = *mm2 * 1e-6, op.delivery_pressure_Pa_abs.reset();
      const auto result = gerosim::solver::solve(model, operating.model, op, operating.options);
      check(point["expect"].as_array(), nlohmann::json::parse(gerosim::solver::result_json(result, model)),
            fmt::format("{} at {} rpm", file.filename().string(), op.speed_rpm));
    }
  }
}

INSTANTIATE_TEST_SUITE_P(Meshes, ExpectedCase, testing::ValuesIn(expectation_files()),
                         [](const testing::TestParamInfo<fs::path>& info) {
                           std::string name = info.param.stem().stem().string();
                           for (char& ch : name)
                             if (!std::isalnum(static_cast<unsigned char>(ch))) ch = '_';
                           return name;
                         });

}  // namespace
