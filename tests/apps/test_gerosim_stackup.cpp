// End-to-end: gerosim-stackup gives the same results whatever the number of threads or MPI
// ranks, resumes a study killed with SIGKILL at a random moment to the same results, rebuilds
// any one sample from the seed and its index, and refuses bad or mismatched input clearly.
#include <fmt/format.h>
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <random>

#include "gerosim_test_paths.hpp"
#include "run_binary.hpp"

namespace fs = std::filesystem;

namespace {

using gerosim::test::RunResult;

std::string slurp(const fs::path& p) {
  std::ifstream in(p);
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

const fs::path& folder() {
  static const fs::path p = [] {
    const fs::path dir = fs::temp_directory_path() / ("gerosim_stackup_app_" + std::to_string(::getpid()));
    fs::remove_all(dir);
    fs::create_directories(dir);
    return dir;
  }();
  return p;
}

// G78 at nominal placement, coarse angle grid: 10 samples of about a quarter second each.
fs::path study(const std::string& name = "study", const std::string& extra = "") {
  const fs::path path = folder() / (name + ".toml");
  std::ofstream(path) << fmt::format(R"(name = "test study"
case = "{0}/g78/g78.toml"
operating = "{0}/g78/g78_operating.toml"
[sampling]
method = "latin_hypercube"
samples = 10
seed = 11
angle_steps = 180
[[parameters]]
name = "inner_profile_offset_mm"
tolerance = 0.006
[[parameters]]
name = "eccentricity_mm"
tolerance = 0.004
[[parameters]]
name = "lateral_gap_um"
distribution = "uniform"
tolerance = 5.0
[[outputs]]
name = "displacement_cm3_per_rev"
[[outputs]]
name = "delivery_flow_lpm"
[[outputs]]
name = "volumetric_efficiency"
lower = 0.85
{1})", gerosim::test::meshes_dir, extra);
  return path;
}

RunResult stackup(const std::string& arguments) { return gerosim::test::run_binary(gerosim::test::gerosim_stackup, arguments); }

// The reference: one thread, uninterrupted.
const fs::path& reference() {
  static const fs::path out = [] {
    const fs::path o = folder() / "serial";
    const RunResult r = stackup(fmt::format("run {} -j 1 -o {}", study().string(), o.string()));
    EXPECT_EQ(r.exit_code, 0) << r.err;
    return o;
  }();
  return out;
}

}  // namespace

TEST(GerosimStackup, WritesDatabaseTablesAndPlotsWithUnitsInTheColumns) {
  const fs::path& out = reference();
  for (const char* f : {"results.sqlite", "results.csv", "results.json", "summary.json", "run.json", "histograms.svg",
                        "tornado.svg", "scatter.svg"})
    EXPECT_TRUE(fs::exists(out / f)) << f;
  const std::string csv = slurp(out / "results.csv");
  EXPECT_EQ(csv.substr(0, csv.find('\n')),
            "sample,status,inner_profile_offset_mm,eccentricity_mm,lateral_gap_um,displacement_cm3_per_rev,"
            "delivery_flow_lpm@1000rpm_10bar,volumetric_efficiency@1000rpm_10bar,reason");
  const nlohmann::json summary = nlohmann::json::parse(slurp(out / "summary.json"));
  EXPECT_EQ(summary["counts"]["samples"], 10);
  EXPECT_EQ(summary["outputs"].size(), 3u);
  EXPECT_EQ(summary["sensitivities"].size(), 9u);
  // The displacement follows the eccentricity (V ~ e): its strongest sensitivity.
  double best = 0;
  std::string strongest;
  for (const auto& s : summary["sensitivities"])
    if (s["output"] == "displacement_cm3_per_rev" && std::abs(s["src"].get<double>()) > best)
      best = std::abs(s["src"].get<double>()), strongest = s["parameter"];
  EXPECT_EQ(strongest, "eccentricity_mm");
}

TEST(GerosimStackup, OneAndTwoThreadsGiveIdenticalResults) {
  const fs::path out = folder() / "two_threads";
  const RunResult r = stackup(fmt::format("run {} -j 2 -o {}", study().string(), out.string()));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(slurp(out / "results.csv"), slurp(reference() / "results.csv"));
  EXPECT_EQ(slurp(out / "summary.json"), slurp(reference() / "summary.json"));
  EXPECT_NE(r.err.find("samples/s"), std::string::npos) << r.err;  // progress with a rate
}

TEST(GerosimStackup, ResumesAfterKillMinusNineToIdenticalResults) {
  const fs::path out = folder() / "killed";
  // At a random moment after the first sample is in the database (its progress line comes after
  // the commit) and well before a run as long as the reference one would end.
  const double run_s = nlohmann::json::parse(slurp(reference() / "run.json"))["wall_time_s"].get<double>();
  std::random_device entropy;
  const double delay_s = std::uniform_real_distribution<double>(0.0, 0.5)(entropy) * run_s;
  SCOPED_TRACE(fmt::format("killed {:.2f} s after the first sample", delay_s));
  const fs::path log = folder() / "killed.log";
  const std::string script = fmt::format(
      "{} run {} -j 1 -o {} >/dev/null 2>{} & pid=$!; for i in $(seq 3000); do grep -q 'samples:' {} && break; sleep 0.02; done; "
      "sleep {:.3f}; kill -9 $pid; wait $pid",
      gerosim::test::gerosim_stackup, study().string(), out.string(), log.string(), log.string(), delay_s);
  std::system(script.c_str());
  ASSERT_TRUE(fs::exists(out / "results.sqlite"));
  const RunResult again = stackup(fmt::format("run {} -o {}", study().string(), out.string()));
  EXPECT_EQ(again.exit_code, 3);  // without --resume an earlier run is never overwritten
  EXPECT_NE(again.err.find("--resume"), std::string::npos) << again.err;
  const RunResult resumed = stackup(fmt::format("run {} --resume -j 2 -o {}", study().string(), out.string()));
  ASSERT_EQ(resumed.exit_code, 0) << resumed.err;
  const nlohmann::json run = nlohmann::json::parse(slurp(out / "run.json"));
  EXPECT_LT(run["samples_before"].get<int>(), 10);  // it was killed mid-run
  EXPECT_EQ(run["samples_before"].get<int>() + run["samples_run"].get<int>(), 10);  // nothing run twice
  EXPECT_EQ(slurp(out / "results.csv"), slurp(reference() / "results.csv"));
  EXPECT_EQ(slurp(out / "summary.json"), slurp(reference() / "summary.json"));
}

TEST(GerosimStackup, TwoMpiRanksGiveIdenticalResults) {
  if (std::string(gerosim::test::mpiexec).empty()) GTEST_SKIP() << "built without MPI";
  const fs::path out = folder() / "mpi";
  const RunResult r = gerosim::test::run_binary(
      fmt::format("OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 OMPI_MCA_btl=self,vader,tcp OMPI_MCA_btl_vader_single_copy_mechanism=none {} --oversubscribe -n 2",
                  gerosim::test::mpiexec),
      fmt::format("{} run {} -j 1 -o {}", gerosim::test::gerosim_stackup, study().string(), out.string()));
  ASSERT_EQ(r.exit_code, 0) << r.out << r.err;
  EXPECT_NE(r.err.find("on 2 rank(s)"), std::string::npos) << r.err;
  EXPECT_EQ(slurp(out / "results.csv"), slurp(reference() / "results.csv"));
  EXPECT_EQ(slurp(out / "summary.json"), slurp(reference() / "summary.json"));
}

TEST(GerosimStackup, RebuildsOneSampleFromTheSeedAndItsIndexAlone) {
  const RunResult r = stackup(fmt::format("sample {} 7", study().string()));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const nlohmann::json sample = nlohmann::json::parse(r.out);
  const nlohmann::json all = nlohmann::json::parse(slurp(reference() / "results.json"));
  EXPECT_EQ(sample["inputs"], all["samples"][7]["inputs"]);
  EXPECT_EQ(sample["outputs"], all["samples"][7]["outputs"]);
  const RunResult bad = stackup(fmt::format("sample {} 10", study().string()));
  EXPECT_EQ(bad.exit_code, 3);
  EXPECT_NE(bad.err.find("the study has 10 (0 to 9)"), std::string::npos) << bad.err;
}

TEST(GerosimStackup, RefusesToResumeAChangedStudyAndNamesBadKeys) {
  const fs::path out = folder() / "changed";
  fs::create_directories(out);
  fs::copy_file(reference() / "results.sqlite", out / "results.sqlite");
  const RunResult changed = stackup(fmt::format("run {} --resume -o {}", study("changed", "upper = 0.99").string(), out.string()));
  EXPECT_EQ(changed.exit_code, 3);
  EXPECT_NE(changed.err.find("SHA-256"), std::string::npos) << changed.err;
  const RunResult typo = stackup(fmt::format("run {} -o {}", study("typo", "colour = 3").string(), (folder() / "typo").string()));
  EXPECT_EQ(typo.exit_code, 3);
  EXPECT_NE(typo.err.find("typo.toml:26:"), std::string::npos) << typo.err;
  EXPECT_NE(typo.err.find("unknown key 'outputs[2].colour'"), std::string::npos) << typo.err;
}

TEST(GerosimStackup, ExportRewritesTheSameResultsFromTheDatabase) {
  const fs::path out = folder() / "export";
  fs::create_directories(out);
  fs::copy_file(reference() / "results.sqlite", out / "results.sqlite");
  const RunResult r = stackup(fmt::format("export {} -o {}", study().string(), out.string()));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(slurp(out / "results.csv"), slurp(reference() / "results.csv"));
  EXPECT_NE(r.out.find("10 samples: 10 ok"), std::string::npos) << r.out;
}

TEST(GerosimStackup, TwoRunsOnOneFolderCannotMixAndFreshLeavesNoOldOutputs) {
  // Two different studies started together on one folder: the second fails at once naming the
  // first, and the folder ends up holding one study, labelled as that study.
  const fs::path out = folder() / "contended";
  const fs::path other = study("other");  // another study file: another study hash
  const fs::path log = folder() / "contended.log";
  const std::string script = fmt::format(
      "{0} run {1} -j 1 -o {2} >/dev/null 2>{3} & pid=$!; for i in $(seq 3000); do grep -q 'samples:' {3} && break; "
      "sleep 0.02; done; {0} run {4} -j 1 -o {2} > {5}.out 2> {5}.err; echo $? > {5}.rc; wait $pid",
      gerosim::test::gerosim_stackup, study().string(), out.string(), log.string(), other.string(),
      (folder() / "second").string());
  std::system(script.c_str());
  EXPECT_EQ(slurp(folder() / "second.rc"), "5\n");
  EXPECT_NE(slurp(folder() / "second.err").find("in use by another gerosim process"), std::string::npos)
      << slurp(folder() / "second.err");
  EXPECT_EQ(slurp(out / "results.csv"), slurp(reference() / "results.csv"));
  EXPECT_TRUE(fs::exists(out / "manifest.json"));
  // --fresh of another study removes the old outputs before its database exists: killed early,
  // it leaves no results.csv, summary.json or plots of the first study.
  const std::string fresh = fmt::format(
      "{} run {} --fresh -j 1 -o {} >/dev/null 2>{}.fresh & pid=$!; for i in $(seq 3000); do grep -q 'samples:' {}.fresh "
      "&& break; sleep 0.02; done; kill -9 $pid; wait $pid",
      gerosim::test::gerosim_stackup, other.string(), out.string(), log.string(), log.string());
  std::system(fresh.c_str());
  for (const char* name : {"results.csv", "summary.json", "histograms.svg", "manifest.json"})
    EXPECT_FALSE(fs::exists(out / name)) << name;
}

TEST(GerosimStackup, ExportDistrustsOutputsThatDoNotMatchTheirManifest) {
  // Outputs changed after the run: export says so and writes them anew from the database.
  const fs::path out = folder() / "tampered";
  fs::create_directories(out);
  for (const auto& e : fs::directory_iterator(reference())) fs::copy(e.path(), out / e.path().filename(), fs::copy_options::recursive);
  std::ofstream(out / "results.csv") << "not the study's results\n";
  const RunResult r = stackup(fmt::format("export {} -o {}", study().string(), out.string()));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.err.find("does not match"), std::string::npos) << r.err;
  EXPECT_EQ(slurp(out / "results.csv"), slurp(reference() / "results.csv"));
}
