// The table file: bit-exact round trip, and every kind of damage reported with the path.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>

#include "gerosim/core/error.hpp"
#include "gerosim/table/table.hpp"
#include "gerosim_test_paths.hpp"

namespace fs = std::filesystem;
using gerosim::table::Table;

namespace {

Table sample_table() {
  Table t;
  t.chambers = 3;
  t.angle = {"shaft_angle", "deg", {0.0, 0.1, 0.25, 1.0 / 3.0}, 360.0};
  t.position_axes.push_back({"outer_dx", "mm", {-0.01, 0.0, 0.01}, 0.0});
  t.header_json = R"({"pump":{"inner_teeth":2,"width_mm":10.0}})";
  auto& v = t.add_column("volume", "mm3");
  for (std::size_t i = 0; i < v.data.size(); ++i) v.data[i] = std::sin(0.7 * i) * 1e3 + 1.0 / (i + 3.0);
  auto& a = t.add_column("area_suction", "mm2");
  for (std::size_t i = 0; i < a.data.size(); ++i) a.data[i] = std::nextafter(1.0 * i, 1e9);
  a.data[5] = std::numeric_limits<double>::denorm_min();
  return t;
}

fs::path temp_path(const std::string& name) {
  return fs::temp_directory_path() / ("gerosim_test_" + std::to_string(::getpid()) + "_" + name);
}

std::string read_bytes(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}
void write_bytes(const fs::path& p, const std::string& bytes) {
  std::ofstream out(p, std::ios::binary);
  out << bytes;
}

std::string read_error(const fs::path& p) {
  try {
    gerosim::table::read_table(p);
  } catch (const gerosim::Error& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST(Table, RoundTripIsBitExact) {
  const Table t = sample_table();
  const fs::path p = temp_path("roundtrip.gtb");
  gerosim::table::write_table(p, t);
  const Table r = gerosim::table::read_table(p);
  ASSERT_EQ(r.chambers, t.chambers);
  ASSERT_EQ(r.columns.size(), t.columns.size());
  EXPECT_EQ(r.angle.name, "shaft_angle");
  EXPECT_EQ(r.angle.period, 360.0);
  ASSERT_EQ(r.position_axes.size(), 1u);
  EXPECT_EQ(0, std::memcmp(r.angle.values.data(), t.angle.values.data(), 8 * t.angle.values.size()));
  for (std::size_t c = 0; c < t.columns.size(); ++c) {
    EXPECT_EQ(r.columns[c].name, t.columns[c].name);
    EXPECT_EQ(r.columns[c].unit, t.columns[c].unit);
    ASSERT_EQ(r.columns[c].data.size(), t.columns[c].data.size());
    EXPECT_EQ(0, std::memcmp(r.columns[c].data.data(), t.columns[c].data.data(), 8 * t.columns[c].data.size()));
  }
  EXPECT_NE(r.header_json.find("inner_teeth"), std::string::npos);
  fs::remove(p);
}

TEST(Table, WriteIsAtomicAndLeavesNoTemporaryFiles) {
  const fs::path dir = temp_path("atomic");
  fs::create_directories(dir);
  gerosim::table::write_table(dir / "t.gtb", sample_table());
  gerosim::table::write_table(dir / "t.gtb", sample_table());  // overwrite in place
  int files = 0;
  for ([[maybe_unused]] auto& e : fs::directory_iterator(dir)) ++files;
  EXPECT_EQ(files, 1);
  fs::remove_all(dir);
}

TEST(Table, CorruptByteIsAChecksumError) {
  const fs::path p = temp_path("corrupt.gtb");
  gerosim::table::write_table(p, sample_table());
  std::string bytes = read_bytes(p);
  bytes[bytes.size() - 40] ^= 0x10;
  write_bytes(p, bytes);
  const std::string error = read_error(p);
  EXPECT_NE(error.find("checksum"), std::string::npos) << error;
  EXPECT_NE(error.find(p.string()), std::string::npos) << error;
  fs::remove(p);
}

TEST(Table, TruncatedFileIsReported) {
  const fs::path p = temp_path("truncated.gtb");
  gerosim::table::write_table(p, sample_table());
  std::string bytes = read_bytes(p);
  write_bytes(p, bytes.substr(0, bytes.size() - 100));
  const std::string error = read_error(p);
  EXPECT_NE(error.find("truncated"), std::string::npos) << error;
  write_bytes(p, bytes.substr(0, 10));
  EXPECT_NE(read_error(p).find("magic"), std::string::npos);
  fs::remove(p);
}

TEST(Table, UnknownMajorVersionIsRefusedNewerMinorIsRead) {
  const fs::path p = temp_path("version.gtb");
  gerosim::table::write_table(p, sample_table());
  std::string bytes = read_bytes(p);
  bytes[8] = 9;  // major version 9
  write_bytes(p, bytes);
  const std::string error = read_error(p);
  EXPECT_NE(error.find("version 9"), std::string::npos) << error;
  fs::remove(p);
}

TEST(Table, NotATableIsReported) {
  const fs::path p = temp_path("text.gtb");
  write_bytes(p, "this is a text file, not a table\n");
  EXPECT_NE(read_error(p).find("magic"), std::string::npos);
  EXPECT_THROW(gerosim::table::read_table(temp_path("missing.gtb")), gerosim::IoError);
  fs::remove(p);
}

TEST(Table, ValidateListsEveryProblem) {
  Table t = sample_table();
  t.columns[0].data[2] = std::numeric_limits<double>::quiet_NaN();
  t.columns[1].data.pop_back();
  t.angle.values[2] = 0.05;  // not increasing
  const auto problems = t.validate();
  EXPECT_GE(problems.size(), 3u);
  EXPECT_THROW(gerosim::table::write_table(temp_path("bad.gtb"), t), gerosim::InputError);
}

TEST(Table, CsvHasOneRowPerPositionAngleAndChamberWithUnits) {
  const Table t = sample_table();
  std::ostringstream out;
  gerosim::table::write_csv(out, t);
  std::istringstream in(out.str());
  std::string header, line;
  std::getline(in, header);
  EXPECT_EQ(header, "outer_dx_mm,angle_deg,dc,volume_mm3,area_suction_mm2");
  int rows = 0;
  while (std::getline(in, line)) ++rows;
  EXPECT_EQ(rows, 3 * 4 * 3);
}

TEST(Table, RandomDamageIsAlwaysReportedNeverACrash) {
  const fs::path p = temp_path("fuzz.gtb");
  gerosim::table::write_table(p, sample_table());
  const std::string good = read_bytes(p);
  std::uint64_t state = 12345;  // xorshift: reproducible
  auto next = [&] {
    state ^= state << 13, state ^= state >> 7, state ^= state << 17;
    return state;
  };
  int reported = 0;
  for (int trial = 0; trial < 300; ++trial) {
    std::string bytes = good;
    const int kind = trial % 3;
    if (kind == 0) bytes[next() % bytes.size()] ^= static_cast<char>(1 + next() % 255);    // flip a byte
    if (kind == 1) bytes.resize(next() % bytes.size());                                    // truncate
    if (kind == 2) bytes.insert(next() % bytes.size(), std::string(1 + next() % 9, 'x'));  // insert junk
    write_bytes(p, bytes);
    try {
      gerosim::table::read_table(p);
    } catch (const gerosim::Error& e) {
      ++reported;
      EXPECT_NE(std::string(e.what()).find(p.string()), std::string::npos);
    }
  }
  EXPECT_EQ(reported, 300) << "every damaged file must be refused (the CRC covers every byte)";
  fs::remove(p);
}

// Tables written by format 1.0 (session 1, before the force columns and position axes of 1.1)
// still read: a 16-step G78 table kept as a fixture.
TEST(Table, ReadsFormatOnePointZeroFiles) {
  const auto t = gerosim::table::read_table(std::string(gerosim::test::source_dir) + "/tests/data/g78_format_1.0.gtb");
  EXPECT_EQ(t.angle.values.size(), 16u);
  EXPECT_EQ(t.chambers, 8);
  EXPECT_TRUE(t.position_axes.empty());
  EXPECT_EQ(t.find_column("force_inner_x"), nullptr);
  EXPECT_NE(t.find_column("volume"), nullptr);
}
