// Safe by default, round two (the second hostile campaign): the thread pool joins and rethrows,
// result sets never remove or clobber files they did not write, lock files are never followed
// through links, nesting is bounded before any recursion, loops over a user's numbers end, and
// text files as editors write them (BOM, CR-only, UTF-16, decimal commas) are read or refused
// clearly.
#include <fmt/format.h>
#include <gtest/gtest.h>
#include <unistd.h>
#include <zlib.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <thread>

#include "gerosim/core/atomic_file.hpp"
#include "gerosim/core/error.hpp"
#include "gerosim/core/folder_lock.hpp"
#include "gerosim/core/json_limits.hpp"
#include "gerosim/core/parallel.hpp"
#include "gerosim/core/ranges.hpp"
#include "gerosim/core/text_file.hpp"
#include "gerosim/core/toml_section.hpp"
#include "gerosim/geometry/cad_io.hpp"
#include "gerosim/table/table.hpp"
#include "gerosim_test_paths.hpp"
#include "scratch_files.hpp"

namespace fs = std::filesystem;

namespace {

fs::path scratch(const std::string& name) { return gerosim::test::scratch_folder("safety", name); }

std::string read(const fs::path& p) { return gerosim::test::read_bytes(p); }

void write(const fs::path& p, const std::string& text) { std::ofstream(p, std::ios::binary) << text; }

TEST(ThreadPool, AnItemThatThrowsStopsTheOthersAndIsRethrownAfterTheJoin) {
  std::atomic<int> ran{0};
  EXPECT_THROW(gerosim::parallel_for(1000, 4,
                                     [&](int i) {
                                       ++ran;
                                       if (i == 10) throw std::runtime_error("item 10");
                                       std::this_thread::sleep_for(std::chrono::microseconds(200));
                                     }),
               std::runtime_error);
  EXPECT_LT(ran.load(), 1000) << "the others stop taking items";
}

TEST(ThreadPool, AProgressCallbackThatThrowsIsRethrownNotAnAbort) {
  // The callback runs on the calling thread between its items, outside the items' own handler.
  EXPECT_THROW(gerosim::parallel_for(
                   200, 3, [](int) {}, [](int, int) { throw std::runtime_error("Ctrl-C in the callback"); }),
               std::runtime_error);
}

TEST(ThreadPool, FarMoreThreadsThanItemsOrCoresStillRunEveryItemOnce) {
  std::vector<std::atomic<int>> count(50);
  gerosim::parallel_for(50, 1000000, [&](int i) { ++count[static_cast<std::size_t>(i)]; });
  for (const auto& c : count) EXPECT_EQ(c.load(), 1);
}

TEST(ResultSets, AUsersFilesInTheFolderAreNeverRemoved) {
  // A first run into a folder of the user's own files (no manifest): it writes a.csv only; the
  // user's b.svg (named like an output) and vtk/own.vtk stay. A second run that writes nothing
  // of the first's removes the first's a.csv, and still not the user's files.
  const fs::path folder = scratch("users");
  fs::create_directories(folder / "vtk");
  write(folder / "b.svg", "the user's own");
  write(folder / "vtk" / "own.vtk", "the user's own");
  {
    gerosim::ResultSet set(folder, "test");
    gerosim::write_file_atomically(folder / "a.csv", "first");
    gerosim::write_file_atomically(folder / "vtk" / "frame_0.vtk", "first");
    set.commit();
  }
  EXPECT_EQ(read(folder / "b.svg"), "the user's own");
  {
    gerosim::ResultSet set(folder, "test");
    gerosim::write_file_atomically(folder / "c.json", "second");
    set.commit();
  }
  EXPECT_FALSE(fs::exists(folder / "a.csv")) << "the earlier set's own file goes";
  EXPECT_FALSE(fs::exists(folder / "vtk" / "frame_0.vtk"));
  EXPECT_EQ(read(folder / "b.svg"), "the user's own");
  EXPECT_EQ(read(folder / "vtk" / "own.vtk"), "the user's own");
  EXPECT_NO_THROW(gerosim::verify_result_set(folder));
}

TEST(ResultSets, AUsersFileOfAnOutputsNameIsRefusedNotReplaced) {
  // No earlier set lists summary.json: it is the user's, and the run stops rather than write over
  // it. A file the killed set had begun (listed in .gerosim-set.list) may be replaced.
  const fs::path folder = scratch("clobber");
  write(folder / "summary.json", "the user's own");
  {
    gerosim::ResultSet set(folder, "test");
    EXPECT_THROW(gerosim::write_file_atomically(folder / "summary.json", "ours"), gerosim::IoError);
  }
  EXPECT_EQ(read(folder / "summary.json"), "the user's own");
  fs::remove(folder / "summary.json");
  {
    gerosim::ResultSet killed(folder, "test");
    gerosim::write_file_atomically(folder / "a.csv", "first");
  }  // no commit: the claims stay behind
  {
    gerosim::ResultSet set(folder, "test");
    EXPECT_NO_THROW(gerosim::write_file_atomically(folder / "a.csv", "second"));
    set.commit();
  }
  EXPECT_EQ(read(folder / "a.csv"), "second");
  EXPECT_FALSE(fs::exists(folder / ".gerosim-set.list")) << "a committed set leaves only its manifest";
}

TEST(ResultSets, AManifestCannotAimARemovalOutsideItsFolder) {
  const fs::path root = scratch("aim");
  const fs::path folder = root / "results";
  fs::create_directories(folder);
  write(root / "victim.txt", "keep me");
  write(folder / "manifest.json",
        R"({"kind":"test","files":[{"name":"../victim.txt","bytes":7,"sha256":"x"},{"name":")" +
            (root / "victim.txt").string() + R"(","bytes":7,"sha256":"x"}]})");
  {
    gerosim::ResultSet set(folder, "test");
    gerosim::write_file_atomically(folder / "a.csv", "new");
    set.commit();
  }
  EXPECT_EQ(read(root / "victim.txt"), "keep me");
}

TEST(ResultSets, TheManifestHoldsTheBytesWrittenNotWhatIsOnDiskLater) {
  // Another process replacing a file between its write and the commit must not pass as ours.
  const fs::path folder = scratch("bytes");
  gerosim::ResultSet set(folder, "test");
  gerosim::write_file_atomically(folder / "summary.json", "ours");
  write(folder / "summary.json", "another run's");
  set.commit();
  EXPECT_THROW(gerosim::verify_result_set(folder), gerosim::IoError);
}

TEST(ResultSets, ASecondSetInTheSameProcessSharesTheFolderLock) {
  // A stack-up opens a set inside its run's lock; the lock is shared, not waited for.
  const fs::path folder = scratch("shared");
  const gerosim::FolderLock run(folder, "run", gerosim::FolderLock::Wait::yes, ".gerosim-outputs.lock");
  gerosim::ResultSet set(folder, "test");
  gerosim::write_file_atomically(folder / "a.csv", "x");
  set.commit();
  EXPECT_NO_THROW(gerosim::verify_result_set(folder));
}

TEST(SharedFolders, APlantedLockFileLinkIsRefusedAndItsTargetKept) {
  const fs::path folder = scratch("planted");
  write(folder / "victim.txt", "precious");
  fs::create_symlink(folder / "victim.txt", folder / ".gerosim.lock");
  EXPECT_THROW(gerosim::FolderLock(folder, "run"), gerosim::IoError);
  fs::create_hard_link(folder / "victim.txt", folder / ".gerosim-outputs.lock");
  EXPECT_THROW(gerosim::ResultSet(folder, "test"), gerosim::IoError);
  EXPECT_EQ(read(folder / "victim.txt"), "precious");
}

TEST(SharedFolders, TemporariesHaveUnpredictableNamesAndNeverFollowALink) {
  // The old names were ".NAME.gerosim-tmp.PID.N": a link planted at every such name for the
  // next counters must neither receive the bytes nor stop the write.
  const fs::path folder = scratch("temporaries");
  write(folder / "victim.txt", "precious");
  for (int n = 0; n < 64; ++n)
    fs::create_symlink(folder / "victim.txt", folder / fmt::format(".out.csv.gerosim-tmp.{}.{}", ::getpid(), n));
  gerosim::write_file_atomically(folder / "out.csv", "result");
  EXPECT_EQ(read(folder / "out.csv"), "result");
  EXPECT_EQ(read(folder / "victim.txt"), "precious");
}

TEST(Nesting, JsonDepthIsMeasuredWithoutRecursionAndStringsSkipped) {
  EXPECT_TRUE(gerosim::json_depth_within(R"({"a":[1,{"b":"[[[[[[[[["}]})", 3));
  EXPECT_FALSE(gerosim::json_depth_within(R"({"a":[1,{"b":[2]}]})", 3));
  EXPECT_TRUE(gerosim::json_depth_within(R"({"a":"\"[[[[["})", 1));
  EXPECT_FALSE(gerosim::json_depth_within(std::string(100000, '[') + std::string(100000, ']'), 64));
}

// A table file whose JSON header is replaced by `header` (sizes and checksum made right).
std::string table_with_header(const std::string& header) {
  gerosim::table::Table t;
  t.angle = {"shaft_angle", "deg", {0, 90, 180, 270}, 360};
  t.chambers = 1;
  t.columns.push_back({"volume", "mm3", {1, 2, 3, 4}});
  t.header_json = "{}";
  const fs::path path = scratch("nested") / "t.gtb";
  gerosim::table::write_table(path, t);
  std::string bytes = read(path);
  std::uint64_t old_size = 0;
  std::memcpy(&old_size, bytes.data() + 16, 8);
  std::string text = header;
  while ((24 + text.size()) % 8 != 0) text.push_back(' ');
  const std::uint64_t size = text.size();
  std::string out = bytes.substr(0, 16) + std::string(reinterpret_cast<const char*>(&size), 8) + text +
                    bytes.substr(24 + old_size, bytes.size() - 24 - old_size - 4);
  const std::uint32_t crc = static_cast<std::uint32_t>(
      ::crc32(0, reinterpret_cast<const Bytef*>(out.data()), static_cast<uInt>(out.size())));
  out.append(reinterpret_cast<const char*>(&crc), 4);
  return out;
}

TEST(Nesting, ATableHeaderNested100000DeepIsAClearErrorNotAStackOverflow) {
  const fs::path path = scratch("nested_table") / "deep.gtb";
  write(path, table_with_header(std::string(100000, '[') + std::string(100000, ']')));
  try {
    gerosim::table::read_table(path);
    FAIL() << "read";
  } catch (const gerosim::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("nested deeper than 64"), std::string::npos) << e.what();
  }
}

TEST(Nesting, ATomlKeyOf200000DottedPartsIsRefusedAtItsLineAtOnce) {
  const fs::path path = scratch("toml") / "deep.toml";
  std::string key = "a";
  for (int i = 0; i < 200000; ++i) key += ".a";
  write(path, "name = \"x\"\n# a comment.with.dots.\ntext = \"a.b.c.d.e\"\n" + key + " = 1\n");
  const auto start = std::chrono::steady_clock::now();
  try {
    gerosim::parse_toml_file(path);
    FAIL() << "parsed";
  } catch (const gerosim::InputError& e) {
    EXPECT_NE(std::string(e.what()).find(":4:"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("200001 dotted parts"), std::string::npos) << e.what();
  }
  EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count(), 10.0);
  // Dots in strings, comments, multi-line strings and table headers of a few parts are keys' business only.
  write(path, "[a.b.c]\nx = \"1.2.3.4.5.6.7.8.9.10.11.12.13.14.15.16.17.18.19.20.21.22.23.24.25.26.27.28.29.30.31.32.33.34\"\n"
              "y = '''\n" + key.substr(0, 200) + " = 1\n'''\n");
  EXPECT_NO_THROW(gerosim::parse_toml_file(path));
}

TEST(TextFiles, ByteOrderMarksAndLineEndsAsEditorsWriteThem) {
  EXPECT_EQ(gerosim::normalised_text("\xEF\xBB\xBFname = 1\n", "f"), "name = 1\n");
  EXPECT_EQ(gerosim::normalised_text("a = 1\rb = 2\r", "f"), "a = 1\nb = 2\n");
  EXPECT_EQ(gerosim::normalised_text("a = 1\r\nb = 2\r\n", "f"), "a = 1\r\nb = 2\r\n");
  for (const std::string utf16 : {std::string("\xFF\xFEn\0a\0", 6), std::string("\xFE\xFF\0n\0a", 6)}) {
    try {
      gerosim::normalised_text(utf16, "case.toml");
      FAIL();
    } catch (const gerosim::InputError& e) {
      EXPECT_NE(std::string(e.what()).find("case.toml: the file is UTF-16"), std::string::npos) << e.what();
    }
  }
  EXPECT_THROW(gerosim::normalised_text(std::string("n\0a\0m\0e\0", 8), "f"), gerosim::InputError);
}

TEST(TextFiles, ATomlCaseWithABomAndCrOnlyLineEndsReads) {
  const fs::path path = scratch("bom") / "c.toml";
  write(path, "\xEF\xBB\xBFname = \"x\"\r[a]\rb = 2\r");
  const toml::table t = gerosim::parse_toml_file(path);
  EXPECT_EQ(t["a"]["b"].value_or(0), 2);
}

// The loops of `file` read as is and as an editor would save it again (UTF-8 BOM and the line
// ends `eol`) must be the same points, to `tolerance` mm.
void expect_same_loops(const fs::path& file, const std::string& resaved_text, const std::string& name, double tolerance) {
  const fs::path copy = scratch("resaved") / name;
  write(copy, resaved_text);
  const auto a = gerosim::geometry::read_cad_loops(file), b = gerosim::geometry::read_cad_loops(copy);
  ASSERT_EQ(a.size(), b.size()) << name;
  for (std::size_t i = 0; i < a.size(); ++i) {
    ASSERT_EQ(a[i].points.size(), b[i].points.size()) << name;
    for (std::size_t k = 0; k < a[i].points.size(); ++k) {
      EXPECT_NEAR(a[i].points[k].x, b[i].points[k].x, tolerance) << name;
      EXPECT_NEAR(a[i].points[k].y, b[i].points[k].y, tolerance) << name;
    }
  }
}

std::string with_line_ends(const std::string& text, const std::string& eol) {
  std::string out;
  for (char c : text)
    if (c == '\n') out += eol;
    else if (c != '\r') out += c;
  return out;
}

TEST(TextFiles, DxfAndAsciiStlWithABomAndAnyLineEndsReadAsTheOriginal) {
  const fs::path dxf = fs::path(gerosim::test::meshes_dir) / "g78" / "g78_inner.dxf";
  for (const std::string eol : {"\r\n", "\r"})
    expect_same_loops(dxf, "\xEF\xBB\xBF" + with_line_ends(read(dxf), eol), "inner.dxf", 0.0);
  // The binary G78 STL as an ASCII one: 9 significant digits give each float back, but ASCII is
  // read in double, so the slice moves within float rounding (1e-6 of 20 mm).
  const fs::path stl = fs::path(gerosim::test::meshes_dir) / "g78" / "g78_inner.stl";
  const std::string binary = read(stl);
  std::uint32_t count = 0;
  std::memcpy(&count, binary.data() + 80, 4);
  std::string ascii = "solid g78\r\n";
  for (std::uint32_t t = 0; t < count; ++t) {
    float v[12];
    std::memcpy(v, binary.data() + 84 + 50ull * t, sizeof v);
    ascii += fmt::format("facet normal {:.9g} {:.9g} {:.9g}\r\n outer loop\r\n", v[0], v[1], v[2]);
    for (int k = 1; k <= 3; ++k) ascii += fmt::format("  vertex {:.9g} {:.9g} {:.9g}\r\n", v[3 * k], v[3 * k + 1], v[3 * k + 2]);
    ascii += " endloop\r\nendfacet\r\n";
  }
  ascii += "endsolid g78\r\n";
  expect_same_loops(stl, "\xEF\xBB\xBF" + ascii, "inner.stl", 2e-5);
}

TEST(TextFiles, ATxtOutlineWithDecimalCommasIsRefusedNotReadAsThreeCoordinates) {
  const fs::path dir = scratch("comma");
  write(dir / "comma.txt", "# x y\n12,5 3\n13,5 4\n14 5\n");
  try {
    gerosim::geometry::read_cad_loops(dir / "comma.txt", {});
    FAIL();
  } catch (const gerosim::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("comma.txt:2"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("decimal comma"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("'12.5'"), std::string::npos) << e.what();
  }
  // Commas as separators (with or without spaces) still read.
  write(dir / "csv.txt", "0,0\n1.5, 0\n1.5,1.5,0\n0 1.5\n");
  const auto loops = gerosim::geometry::read_cad_loops(dir / "csv.txt", {});
  ASSERT_EQ(loops.size(), 1u);
  ASSERT_EQ(loops[0].points.size(), 4u);
  EXPECT_EQ(loops[0].points[2].x, 1.5);
  EXPECT_EQ(loops[0].points[2].y, 1.5);
}

// A DXF of one entity (group codes and values, one per line).
std::string dxf(const std::string& entity) { return "0\nSECTION\n2\nENTITIES\n" + entity + "0\nENDSEC\n0\nEOF\n"; }

TEST(Loops, ArcAnglesOf1e20DegreesEndAtOnce) {
  // `a1 += 2 pi` no longer changes 1e20: the reader spun forever. Angles are now reduced exactly.
  const fs::path dir = scratch("arc");
  for (const char* angles : {"50\n1e20\n51\n90\n", "50\n0\n51\n-1e20\n", "50\n1e12\n51\n1e12\n"}) {
    write(dir / "arc.dxf", dxf(std::string("0\nARC\n8\n0\n10\n0\n20\n0\n40\n10\n") + angles));
    const auto start = std::chrono::steady_clock::now();
    try {
      gerosim::geometry::read_cad_loops(dir / "arc.dxf", {});
    } catch (const gerosim::Error&) {
      // an open arc is refused: what matters is that it ends
    }
    EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count(), 2.0) << angles;
  }
}

TEST(Loops, BulgesAndSplineWeightsOf1e308GiveAClearErrorNotNaNPoints) {
  const fs::path dir = scratch("bulge");
  write(dir / "bulge.dxf", dxf("0\nLWPOLYLINE\n8\n0\n90\n2\n70\n1\n10\n0\n20\n0\n42\n1e308\n10\n10\n20\n0\n"));
  try {
    gerosim::geometry::read_cad_loops(dir / "bulge.dxf", {});
    FAIL();
  } catch (const gerosim::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("bulge 1e+308"), std::string::npos) << e.what();
  }
  // A closed quadratic spline with one weight of 1e308: refused by the weights' ratio.
  std::string spline = "0\nSPLINE\n8\n0\n70\n0\n71\n2\n72\n6\n73\n3\n";
  for (const char* k : {"0", "0", "0", "1", "1", "1"}) spline += std::string("40\n") + k + "\n";
  for (auto [x, y] : {std::pair{"0", "0"}, std::pair{"10", "10"}, std::pair{"20", "0"}})
    spline += fmt::format("10\n{}\n20\n{}\n30\n0\n", x, y);
  for (const char* w : {"1", "1e308", "1"}) spline += std::string("41\n") + w + "\n";
  write(dir / "weights.dxf", dxf(spline));
  try {
    gerosim::geometry::read_cad_loops(dir / "weights.dxf", {});
    FAIL();
  } catch (const gerosim::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("weight"), std::string::npos) << e.what();
  }
}

}  // namespace

namespace {

TEST(Ranges, TheDocsPageIsTheTableOfRanges) {
  // GEROSIM_WRITE_DOCS=1 writes the page anew from the table (after a range changed).
  const fs::path page = fs::path(gerosim::test::source_dir) / "docs" / "input-ranges.md";
  if (std::getenv("GEROSIM_WRITE_DOCS")) write(page, gerosim::ranges_markdown());
  EXPECT_EQ(read(page), gerosim::ranges_markdown()) << "run this test with GEROSIM_WRITE_DOCS=1 to regenerate " << page;
}

TEST(Ranges, EachRangeTakesItsEndsAndRefusesNaNInfinityAndBeyond) {
  for (const gerosim::Range& r : gerosim::all_ranges()) {
    EXPECT_EQ(r.contains(r.lo), !r.open_lo) << r.quantity;
    EXPECT_TRUE(r.contains(r.hi)) << r.quantity;
    EXPECT_FALSE(r.contains(std::nextafter(r.hi, 1e308))) << r.quantity;
    EXPECT_FALSE(r.contains(std::nextafter(r.lo, -1e308))) << r.quantity;
    EXPECT_FALSE(r.contains(std::nan(""))) << r.quantity;
    EXPECT_FALSE(r.contains(std::numeric_limits<double>::infinity())) << r.quantity;
  }
}

}  // namespace
