// Safe by default: every minimised crash reproducer of the hostile campaign gives a gerosim
// error (no crash, hang or foreign exception); inputs must be regular files; outputs go to
// regular files only, never over an input; result sets are whole or refused, also when the
// writer is killed at any rename; a stack-up folder takes one run at a time.
#include <fmt/format.h>
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <sys/sysmacros.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <csignal>
#include <unistd.h>

#include <filesystem>
#include <fstream>

#include "gerosim/core/atomic_file.hpp"
#include "gerosim/core/error.hpp"
#include "gerosim/core/folder_lock.hpp"
#include "gerosim/core/toml_section.hpp"
#include "gerosim/geometry/cad_io.hpp"
#include "gerosim/geometry/case_file.hpp"
#include "gerosim/table/table.hpp"
#include "gerosim_test_paths.hpp"
#include "scratch_files.hpp"

namespace fs = std::filesystem;

namespace {

fs::path scratch(const std::string& name) { return gerosim::test::scratch_folder("reliability", name); }

std::string read(const fs::path& p) { return gerosim::test::read_bytes(p); }

// Runs f and returns the gerosim error message; fails the test on success or on any other
// exception (which an app would report as an internal error).
template <class F>
std::string gerosim_error_of(F&& f, const std::string& what) {
  try {
    f();
  } catch (const gerosim::Error& e) {
    return e.what();
  } catch (const std::exception& e) {
    ADD_FAILURE() << what << ": not a gerosim error: " << e.what();
    return e.what();
  }
  ADD_FAILURE() << what << ": accepted";
  return {};
}

}  // namespace

TEST(Reliability, EveryCrashReproducerGivesAGerosimError) {
  const fs::path dir = scratch("regressions");
  int checked = 0;
  for (const auto& entry : fs::directory_iterator(fs::path(gerosim::test::source_dir) / "tests/fuzz/regressions")) {
    const std::string name = entry.path().filename().string();
    const std::string kind = name.substr(0, name.find('-'));
    const fs::path copy = dir / (name + "." + (kind == "case" ? "toml" : kind == "table" ? "gtb" : kind));
    fs::copy_file(entry.path(), copy, fs::copy_options::overwrite_existing);
    const std::string message = gerosim_error_of(
        [&] {
          if (kind == "table") gerosim::table::read_table(copy);
          else if (kind == "case") gerosim::geometry::load_case(copy);
          else gerosim::geometry::read_cad_loops(copy);
        },
        name);
    EXPECT_NE(message.find(copy.string()), std::string::npos) << name << ": the message names the file: " << message;
    ++checked;
  }
  EXPECT_GE(checked, 30);
}

TEST(Reliability, FoldersAndDevicesAreRefusedAsInputs) {
  const fs::path dir = scratch("dirs");
  for (const char* name : {"x.dxf", "x.stl", "x.txt", "x.step", "x.gtb", "x.toml"}) {
    fs::create_directories(dir / name);
    const std::string message = gerosim_error_of(
        [&] {
          const std::string n = name;
          if (n.ends_with(".gtb")) gerosim::table::read_table(dir / name);
          else if (n.ends_with(".toml")) gerosim::parse_toml_file(dir / name);
          else gerosim::geometry::read_cad_loops(dir / name);
        },
        name);
    EXPECT_NE(message.find("is a folder"), std::string::npos) << message;
  }
  ASSERT_EQ(::mkfifo((dir / "fifo.txt").c_str(), 0600), 0);
  EXPECT_NE(gerosim_error_of([&] { gerosim::geometry::read_cad_loops(dir / "fifo.txt"); }, "fifo").find("not a regular file"),
            std::string::npos);
}

TEST(OutputIntegrity, SpecialFilesAreRefusedSymlinksFollowedInputsProtected) {
  const fs::path dir = scratch("outputs");
  // A FIFO and a folder at the output path: refused, left as they were.
  ASSERT_EQ(::mkfifo((dir / "fifo.csv").c_str(), 0600), 0);
  fs::create_directories(dir / "folder.csv");
  for (const char* name : {"fifo.csv", "folder.csv"}) {
    const std::string message = gerosim_error_of([&] { gerosim::write_file_atomically(dir / name, "x"); }, name);
    EXPECT_NE(message.find("regular files only"), std::string::npos) << message;
  }
  struct stat info {};
  ASSERT_EQ(::stat((dir / "fifo.csv").c_str(), &info), 0);
  EXPECT_TRUE(S_ISFIFO(info.st_mode));
  // A character device (a private copy of /dev/null; needs root, as CI is).
  if (::mknod((dir / "null.csv").c_str(), S_IFCHR | 0666, makedev(1, 3)) == 0) {
    EXPECT_NE(gerosim_error_of([&] { gerosim::write_file_atomically(dir / "null.csv", "x"); }, "device").find("character device"),
              std::string::npos);
    ASSERT_EQ(::stat((dir / "null.csv").c_str(), &info), 0);
    EXPECT_TRUE(S_ISCHR(info.st_mode));
  }
  // A symlink: followed, its target replaced in the target's folder, the link kept.
  fs::create_directories(dir / "elsewhere");
  std::ofstream(dir / "elsewhere" / "target.csv") << "old";
  fs::create_symlink(dir / "elsewhere" / "target.csv", dir / "link.csv");
  gerosim::write_file_atomically(dir / "link.csv", "new");
  EXPECT_TRUE(fs::is_symlink(dir / "link.csv"));
  EXPECT_EQ(read(dir / "elsewhere" / "target.csv"), "new");
  // An input of this process (here: a table read) is never replaced, by any name.
  std::ofstream(dir / "input.toml") << "a = 1\n";
  gerosim::parse_toml_file(dir / "input.toml");
  fs::create_symlink(dir / "input.toml", dir / "input-link.toml");
  for (const char* name : {"input.toml", "input-link.toml"}) {
    EXPECT_NE(gerosim_error_of([&] { gerosim::write_file_atomically(dir / name, "x"); }, name).find("inputs"),
              std::string::npos);
  }
  EXPECT_EQ(read(dir / "input.toml"), "a = 1\n");
}

TEST(OutputIntegrity, StaleTemporariesOfDeadProcessesAreRemoved) {
  const fs::path dir = scratch("stale");
  // pid 2^22 + 1 is above Linux's pid_max default range and never a live process here.
  const fs::path stale = dir / ".summary.json.gerosim-tmp.4194305.0";
  const fs::path live = dir / fmt::format(".summary.json.gerosim-tmp.{}.99", ::getppid());
  std::ofstream(stale) << "partial";
  std::ofstream(live) << "in progress";
  gerosim::write_file_atomically(dir / "summary.json", "{}");
  EXPECT_FALSE(fs::exists(stale));
  EXPECT_TRUE(fs::exists(live)) << "a running process's temporary file stays";
  std::size_t files = 0;
  for ([[maybe_unused]] const auto& e : fs::directory_iterator(dir)) ++files;
  EXPECT_EQ(files, 2u);
}

TEST(OutputIntegrity, AKillAtAnyRenameLeavesAWholeSetOrOneThatIsRefused) {
  // The writer is killed just before its k-th rename (fault injection in write_file_atomically):
  // whatever is left, verify_result_set accepts only a complete set of one run.
  auto write_set = [](const fs::path& folder, const std::string& run) {
    gerosim::ResultSet set(folder, "test");
    for (const char* name : {"a.csv", "b.json", "c.svg"}) gerosim::write_file_atomically(folder / name, run + name);
    set.commit();
  };
  for (int kill_at = 1; kill_at <= 4; ++kill_at) {
    const fs::path folder = scratch(fmt::format("kill{}", kill_at));
    write_set(folder, "old ");
    ASSERT_NO_THROW(gerosim::verify_result_set(folder));
    const pid_t child = ::fork();
    ASSERT_GE(child, 0);
    if (child == 0) {
      ::setenv("GEROSIM_TEST_KILL_AT_RENAME", std::to_string(kill_at).c_str(), 1);
      try {
        write_set(folder, "new ");
      } catch (...) {
      }
      ::_exit(0);
    }
    int status = 0;
    ::waitpid(child, &status, 0);
    ASSERT_TRUE(WIFSIGNALED(status) && WTERMSIG(status) == SIGKILL) << "killed at rename " << kill_at;
    // No manifest: refused, although some files are new and some old.
    EXPECT_THROW(gerosim::verify_result_set(folder), gerosim::IoError) << kill_at;
    // The next complete run is accepted and its stale temporaries are gone.
    write_set(folder, "next ");
    EXPECT_NO_THROW(gerosim::verify_result_set(folder));
    EXPECT_EQ(read(folder / "a.csv"), "next a.csv");
    for (const auto& e : fs::directory_iterator(folder))
      EXPECT_EQ(e.path().filename().string().find(".gerosim-tmp."), std::string::npos) << e.path();
  }
  // A file changed after the set was written is a mismatch.
  const fs::path folder = scratch("tampered");
  write_set(folder, "one ");
  std::ofstream(folder / "b.json") << "other run";
  EXPECT_THROW(gerosim::verify_result_set(folder), gerosim::IoError);
}

TEST(OutputIntegrity, AFolderTakesOneRunAtATime) {
  const fs::path folder = scratch("lock");
  const gerosim::FolderLock first(folder, "first run");
  const pid_t child = ::fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    try {
      gerosim::FolderLock second(folder, "second run");
      ::_exit(1);
    } catch (const gerosim::IoError& e) {
      ::_exit(std::string(e.what()).find(fmt::format("pid {}, first run", ::getppid())) != std::string::npos ? 0 : 2);
    }
  }
  int status = 0;
  ::waitpid(child, &status, 0);
  EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << "the second lock fails at once and names the first";
}

TEST(OutputIntegrity, AFullDiskKeepsTheOldFileAndLeavesNoTemporary) {
  // A file-size limit makes the write fail as a full disk does (EFBIG instead of ENOSPC).
  const fs::path dir = scratch("full");
  gerosim::write_file_atomically(dir / "table.csv", "old complete contents\n");
  const pid_t child = ::fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    ::signal(SIGXFSZ, SIG_IGN);
    const rlimit limit{4096, 4096};
    ::setrlimit(RLIMIT_FSIZE, &limit);
    try {
      gerosim::write_file_atomically(dir / "table.csv", std::string(1 << 20, 'x'));
    } catch (const gerosim::IoError& e) {
      ::_exit(std::string(e.what()).find("table.csv") != std::string::npos ? 0 : 2);
    }
    ::_exit(1);
  }
  int status = 0;
  ::waitpid(child, &status, 0);
  EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << "IoError naming the file";
  EXPECT_EQ(read(dir / "table.csv"), "old complete contents\n");
  std::size_t files = 0;
  for ([[maybe_unused]] const auto& e : fs::directory_iterator(dir)) ++files;
  EXPECT_EQ(files, 1u);
}
