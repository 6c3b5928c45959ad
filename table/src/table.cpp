#include "gerosim/table/table.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <bit>
#include <boost/endian/conversion.hpp>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <iterator>
#include <nlohmann/json.hpp>
#include <string_view>
#include <zlib.h>

#include <fcntl.h>
#include <sys/mman.h>
#include <unistd.h>

#include "gerosim/core/atomic_file.hpp"
#include "gerosim/core/error.hpp"
#include "gerosim/core/json_limits.hpp"

namespace gerosim::table {

namespace {

using nlohmann::json;

constexpr char magic[8] = {'G', 'E', 'R', 'O', 'T', 'B', 'L', '\n'};
constexpr std::uint32_t byte_order_mark = 0x01020304u;
constexpr std::size_t fixed_header_bytes = 24;

// All multi-byte values are little-endian on disk, whatever the host.
template <class T>
void put(std::string& out, T value) {
  boost::endian::native_to_little_inplace(value);
  out.append(reinterpret_cast<const char*>(&value), sizeof value);
}
void put_double(std::string& out, double value) { put(out, std::bit_cast<std::uint64_t>(value)); }

template <class T>
T get(std::string_view in, std::size_t offset) {
  T value;
  std::memcpy(&value, in.data() + offset, sizeof value);
  return boost::endian::little_to_native(value);
}

// The doubles stored at a byte address, read one by one (no alignment needed): an iterator, so
// that a vector is filled from them in one pass.
struct LittleEndianDoubles {
  using iterator_category = std::forward_iterator_tag;
  using value_type = double;
  using difference_type = std::ptrdiff_t;
  using pointer = const double*;
  using reference = double;
  const char* at;
  double operator*() const {
    double v;
    std::memcpy(&v, at, sizeof v);
    return v;
  }
  LittleEndianDoubles& operator++() { return at += 8, *this; }
  LittleEndianDoubles operator++(int) {
    LittleEndianDoubles before = *this;
    at += 8;
    return before;
  }
  bool operator==(const LittleEndianDoubles& o) const { return at == o.at; }
  bool operator!=(const LittleEndianDoubles& o) const { return at != o.at; }
};

// A table file mapped read-only: the solver reads megabytes per process, and a mapping spares
// the zero-filled buffer and the copy into it (about a tenth of a one-point run on G78).
class MappedFile {
public:
  MappedFile(const std::filesystem::path& path, std::size_t size, const std::string& where) : size_(size) {
    const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
    if (fd < 0) throw IoError(fmt::format("{}: cannot open table file: {}", where, std::strerror(errno)));
    if (size_ > 0) {
      data_ = ::mmap(nullptr, size_, PROT_READ, MAP_PRIVATE, fd, 0);
      if (data_ == MAP_FAILED) {
        const int error = errno;
        ::close(fd);
        throw IoError(fmt::format("{}: cannot map the table file: {}", where, std::strerror(error)));
      }
    }
    ::close(fd);
  }
  ~MappedFile() {
    if (size_ > 0) ::munmap(data_, size_);
  }
  MappedFile(const MappedFile&) = delete;
  MappedFile& operator=(const MappedFile&) = delete;
  std::string_view bytes() const { return {static_cast<const char*>(data_), size_}; }

private:
  void* data_ = nullptr;
  std::size_t size_;
};

// CRC-32 (ISO-HDLC, as Boost's crc_32_type) by zlib: several times faster than a table per
// byte on the megabytes of a table, which every solver process reads.
std::uint32_t crc32(const char* data, std::size_t size) {
  uLong crc = ::crc32(0L, Z_NULL, 0);
  while (size > 0) {  // zlib takes the length as uInt
    const uInt chunk = static_cast<uInt>(std::min<std::size_t>(size, 1u << 30));
    crc = ::crc32(crc, reinterpret_cast<const Bytef*>(data), chunk);
    data += chunk, size -= chunk;
  }
  return static_cast<std::uint32_t>(crc);
}

json axis_json(const Axis& axis) {
  return {{"name", axis.name}, {"unit", axis.unit}, {"size", axis.values.size()},
          {"period", axis.period}};
}

void check_axis(const Axis& axis, std::vector<std::string>& problems) {
  if (axis.name.empty()) problems.push_back("an axis has no name");
  if (axis.values.empty()) problems.push_back(fmt::format("axis '{}' is empty", axis.name));
  for (std::size_t i = 0; i < axis.values.size(); ++i) {
    if (!std::isfinite(axis.values[i])) {
      problems.push_back(fmt::format("axis '{}' value {} is not finite", axis.name, i));
    } else if (i > 0 && !(axis.values[i] > axis.values[i - 1])) {
      problems.push_back(
          fmt::format("axis '{}' is not strictly increasing at index {}", axis.name, i));
      break;
    }
  }
  if (axis.period < 0 || !std::isfinite(axis.period))
    problems.push_back(fmt::format("axis '{}' has an invalid period {}", axis.name, axis.period));
  if (axis.period > 0 && !axis.values.empty() &&
      axis.values.back() - axis.values.front() >= axis.period)
    problems.push_back(fmt::format("periodic axis '{}' spans its whole period: the last value "
                                   "must lie before first + period",
                                   axis.name));
}

}  // namespace

std::size_t Table::position_count() const {
  std::size_t count = 1;
  for (const Axis& axis : position_axes) count *= axis.values.size();
  return count;
}

const Column* Table::find_column(const std::string& name) const {
  for (const Column& column : columns)
    if (column.name == name) return &column;
  return nullptr;
}

const Column& Table::column(const std::string& name) const {
  if (const Column* found = find_column(name)) return *found;
  throw InputError(fmt::format("table has no column '{}'", name));
}

Column& Table::add_column(std::string name, std::string unit) {
  columns.push_back({std::move(name), std::move(unit), std::vector<double>(values_per_column())});
  return columns.back();
}

std::vector<std::string> Table::validate() const {
  std::vector<std::string> problems;
  check_axis(angle, problems);
  if (angle.period <= 0) problems.push_back("the angle axis must be periodic (period > 0)");
  for (const Axis& axis : position_axes) check_axis(axis, problems);
  if (chambers <= 0) problems.push_back(fmt::format("chamber count {} must be > 0", chambers));
  if (json::accept(header_json) == false || !json::parse(header_json).is_object())
    problems.push_back("header_json is not a JSON object");
  for (std::size_t c = 0; c < columns.size(); ++c) {
    const Column& column = columns[c];
    if (column.name.empty()) problems.push_back(fmt::format("column {} has no name", c));
    for (std::size_t d = 0; d < c; ++d)
      if (columns[d].name == column.name)
        problems.push_back(fmt::format("column name '{}' appears twice", column.name));
    if (column.data.size() != values_per_column()) {
      problems.push_back(fmt::format("column '{}' has {} values, expected {}", column.name,
                                     column.data.size(), values_per_column()));
      continue;
    }
    for (std::size_t i = 0; i < column.data.size(); ++i)
      if (!std::isfinite(column.data[i])) {
        problems.push_back(fmt::format("column '{}' has a non-finite value at index {}",
                                       column.name, i));
        break;
      }
  }
  return problems;
}

void write_table(const std::filesystem::path& path, const Table& table) {
  if (auto problems = table.validate(); !problems.empty()) {
    std::string joined;
    for (const auto& p : problems) joined += "\n  - " + p;
    throw InputError(fmt::format("{}: refusing to write an invalid table:{}", path.string(), joined));
  }
  json header;
  header["layout"]["chambers"] = table.chambers;
  header["layout"]["angle_axis"] = axis_json(table.angle);
  header["layout"]["position_axes"] = json::array();
  for (const Axis& axis : table.position_axes)
    header["layout"]["position_axes"].push_back(axis_json(axis));
  header["layout"]["columns"] = json::array();
  for (const Column& column : table.columns)
    header["layout"]["columns"].push_back({{"name", column.name}, {"unit", column.unit}});
  header["info"] = json::parse(table.header_json);
  std::string header_text = header.dump(1);
  while ((fixed_header_bytes + header_text.size()) % 8 != 0) header_text.push_back(' ');

  // The whole file is assembled in one buffer of its final size (growing it value by value
  // copied a G78 table's 5.5 MB about twenty times over).
  std::size_t values = table.angle.values.size();
  for (const Axis& axis : table.position_axes) values += axis.values.size();
  for (const Column& column : table.columns) values += column.data.size();
  std::string bytes;
  bytes.reserve(fixed_header_bytes + header_text.size() + 8 * values + 4);
  bytes.append(magic, sizeof magic);
  put<std::uint16_t>(bytes, format_major);
  put<std::uint16_t>(bytes, format_minor);
  put<std::uint32_t>(bytes, byte_order_mark);
  put<std::uint64_t>(bytes, header_text.size());
  bytes += header_text;
  for (double v : table.angle.values) put_double(bytes, v);
  for (const Axis& axis : table.position_axes)
    for (double v : axis.values) put_double(bytes, v);
  for (const Column& column : table.columns)
    for (double v : column.data) put_double(bytes, v);
  put<std::uint32_t>(bytes, crc32(bytes.data(), bytes.size()));
  write_file_atomically(path, bytes);
}

namespace {

// One table file being read: every problem found is collected and reported at once, naming the
// file; sizes are checked against what the file can hold before anything is allocated.
class TableReader {
public:
  TableReader(std::string where, std::string_view bytes) : where_(std::move(where)), bytes_(bytes) {}
  Table read();

private:
  [[noreturn]] void fail() const {
    std::string joined;
    for (const auto& p : problems_) joined += "\n  - " + p;
    throw InputError(fmt::format("{}: not a valid gerosim table:{}", where_, joined));
  }
  [[noreturn]] void fail(const std::string& problem) {
    problems_.push_back(problem);
    fail();
  }
  std::uint64_t check_fixed_header();
  json parse_header(std::uint64_t header_size);
  void read_layout(const json& header, Table& table, std::size_t& value_count) const;
  void read_values(std::vector<double>& values, std::size_t count);

  const std::string where_;
  const std::string_view bytes_;
  std::vector<std::string> problems_;
  std::size_t offset_ = 0;
};

// Magic, format version, byte order, checksum and the header's length.
std::uint64_t TableReader::check_fixed_header() {
  if (bytes_.size() < fixed_header_bytes + 4 || std::memcmp(bytes_.data(), magic, sizeof magic) != 0)
    fail("missing the 'GEROTBL' magic bytes at offset 0 (not a gerosim table, or empty)");
  const auto major = get<std::uint16_t>(bytes_, 8);
  const auto minor = get<std::uint16_t>(bytes_, 10);
  if (major != format_major)
    fail(fmt::format("format version {}.{} is not readable by this gerosim (it reads major "
                     "version {}); rebuild the table with this version's gerosim-geom",
                     major, minor, format_major));
  if (get<std::uint32_t>(bytes_, 12) != byte_order_mark)
    problems_.push_back("byte-order mark is wrong (file corrupt or written with another byte order)");
  const std::uint32_t stored_crc = get<std::uint32_t>(bytes_, bytes_.size() - 4);
  const std::uint32_t actual_crc = crc32(bytes_.data(), bytes_.size() - 4);
  if (stored_crc != actual_crc)
    problems_.push_back(fmt::format("checksum mismatch (stored {:08x}, computed {:08x}): the file "
                                    "is truncated or corrupt",
                                    stored_crc, actual_crc));
  const auto header_size = get<std::uint64_t>(bytes_, 16);
  if (header_size > bytes_.size() - fixed_header_bytes - 4)
    fail(fmt::format("header length {} exceeds the file size {}", header_size, bytes_.size()));
  return header_size;
}

json TableReader::parse_header(std::uint64_t header_size) {
  const std::string_view header_text(reinterpret_cast<const char*>(bytes_.data()) + fixed_header_bytes, header_size);
  if (!json_depth_within(header_text, max_json_depth))
    fail(fmt::format("the JSON header is nested deeper than {} levels (a table header has 4)", max_json_depth));
  json header = json::parse(bytes_.begin() + fixed_header_bytes, bytes_.begin() + fixed_header_bytes + static_cast<long>(header_size),
                            nullptr, false);
  if (header.is_discarded() || !header.is_object()) fail("the JSON header does not parse");
  return header;
}

// The layout: chambers, axes and columns, with every size a count the file can hold and their
// product checked at every factor (sizes whose product wraps around must not pass as small).
void TableReader::read_layout(const json& header, Table& table, std::size_t& value_count) const {
  const std::size_t capacity = (bytes_.size() - offset_) / 8;  // values the file can hold at most
  auto size_of = [&](const json& j, const std::string& what) -> std::size_t {
    if (!j.is_number_unsigned() || j.get<std::uint64_t>() > capacity)
      throw std::length_error(fmt::format("{} = {} is not a count from 0 to {} (what a file of {} bytes can hold)", what,
                                          j.dump(), capacity, bytes_.size()));
    return j.get<std::size_t>();
  };
  const json& layout = header.at("layout");
  const json& chambers = layout.at("chambers");
  if (!chambers.is_number_integer() || chambers.get<long long>() < 1 || chambers.get<long long>() > 1000)
    throw std::length_error(fmt::format("layout.chambers = {} is not a chamber count from 1 to 1000", chambers.dump()));
  table.chambers = chambers.get<int>();
  auto read_axis_meta = [&](const json& j) {
    Axis axis;
    axis.name = j.at("name").get<std::string>();
    axis.unit = j.at("unit").get<std::string>();
    axis.values.resize(size_of(j.at("size"), fmt::format("size of axis '{}'", axis.name)));
    axis.period = j.value("period", 0.0);
    return axis;
  };
  table.angle = read_axis_meta(layout.at("angle_axis"));
  if (layout.at("position_axes").size() > 8)
    throw std::length_error(fmt::format("{} position axes: at most 8 are readable", layout.at("position_axes").size()));
  for (const json& j : layout.at("position_axes")) table.position_axes.push_back(read_axis_meta(j));
  value_count += table.angle.values.size();
  for (const Axis& axis : table.position_axes) value_count += axis.values.size();
  std::size_t per_column = static_cast<std::size_t>(table.chambers);
  auto multiply = [&](std::size_t factor) {
    if (factor != 0 && per_column > capacity / factor)
      throw std::length_error(fmt::format("the axes and chambers describe more values than a file of {} bytes holds", bytes_.size()));
    per_column *= factor;
  };
  multiply(table.angle.values.size());
  for (const Axis& axis : table.position_axes) multiply(axis.values.size());
  if (layout.at("columns").size() > capacity)
    throw std::length_error(fmt::format("{} columns are more than the file holds", layout.at("columns").size()));
  for (const json& j : layout.at("columns")) {
    table.columns.push_back({j.at("name").get<std::string>(), j.at("unit").get<std::string>(), {}});
    if (value_count + per_column > capacity)
      throw std::length_error(fmt::format("the columns describe more values than a file of {} bytes holds", bytes_.size()));
    value_count += per_column;
  }
  table.header_json = header.value("info", json::object()).dump();
}

// Straight from the file on little-endian hosts, without first zero-filling megabytes that are
// then overwritten (7 % of a one-point run on G78).
void TableReader::read_values(std::vector<double>& values, std::size_t count) {
  if constexpr (std::endian::native == std::endian::little) {
    const char* first = bytes_.data() + offset_;
    values.assign(LittleEndianDoubles{first}, LittleEndianDoubles{first + 8 * count});
    offset_ += 8 * count;
  } else {
    values.resize(count);
    for (double& v : values) {
      v = std::bit_cast<double>(get<std::uint64_t>(bytes_, offset_));
      offset_ += 8;
    }
  }
}

Table TableReader::read() {
  const std::uint64_t header_size = check_fixed_header();
  const json header = parse_header(header_size);
  Table table;
  offset_ = fixed_header_bytes + header_size;
  std::size_t value_count = 0;
  try {
    read_layout(header, table, value_count);
  } catch (const json::exception& e) {
    fail(fmt::format("header is missing a required key or has a wrong type: {}", e.what()));
  } catch (const std::length_error& e) {
    fail(e.what());
  }
  const std::size_t expected = offset_ + 8 * value_count + 4;
  if (bytes_.size() != expected)
    fail(fmt::format("file has {} bytes but its header describes {} (truncated?)", bytes_.size(), expected));
  read_values(table.angle.values, table.angle.values.size());
  for (Axis& axis : table.position_axes) read_values(axis.values, axis.values.size());
  for (Column& column : table.columns) read_values(column.data, table.values_per_column());
  for (auto& p : table.validate()) problems_.push_back(p);
  if (!problems_.empty()) fail();
  return table;
}

}  // namespace

Table read_table(const std::filesystem::path& path) {
  const std::string where = path.string();
  require_input_file(path, "table");
  // The file's size is known (a regular file, require_input_file), and checked before the
  // columns are allocated (a 1440-angle table over 25 positions is about 140 MB).
  const std::uintmax_t size = std::filesystem::file_size(path);
  constexpr std::uintmax_t largest = std::uintmax_t{4} << 30;
  if (size > largest)
    throw InputError(fmt::format("{}: the table file has {} bytes: expected at most {} (4 GiB)", where, size, largest));
  const MappedFile file(path, static_cast<std::size_t>(size), where);
  return TableReader(where, file.bytes()).read();
}

std::string case_name(const Table& table) {
  const nlohmann::json info = nlohmann::json::parse(table.header_json, nullptr, false);
  if (info.is_object() && info.contains("provenance") && info["provenance"].is_object() &&
      info["provenance"].contains("case_name") && info["provenance"]["case_name"].is_string())
    return info["provenance"]["case_name"].get<std::string>().substr(0, 80);
  return "pump";
}

Table nominal_position(const Table& table) {
  if (table.position_axes.empty()) return table;
  std::size_t position = 0;
  for (const Axis& axis : table.position_axes) {  // the last axis runs fastest
    std::size_t nearest = 0;
    for (std::size_t i = 0; i < axis.values.size(); ++i)
      if (std::abs(axis.values[i]) < std::abs(axis.values[nearest])) nearest = i;
    position = position * axis.values.size() + nearest;
  }
  Table out;
  out.header_json = table.header_json;
  out.angle = table.angle;
  out.chambers = table.chambers;
  const std::size_t size = table.angle.values.size() * static_cast<std::size_t>(table.chambers);
  for (const Column& c : table.columns)
    out.columns.push_back({c.name, c.unit, std::vector<double>(c.data.begin() + static_cast<std::ptrdiff_t>(position * size),
                                                               c.data.begin() + static_cast<std::ptrdiff_t>((position + 1) * size))});
  return out;
}

}  // namespace gerosim::table
