#include <fmt/format.h>

#include <ostream>

#include "gerosim/table/table.hpp"

namespace gerosim::table {

void write_csv(std::ostream& out, const Table& table) {
  std::string line;
  for (const Axis& axis : table.position_axes) line += fmt::format("{}_{},", axis.name, axis.unit);
  line += fmt::format("angle_{},dc", table.angle.unit);
  for (const Column& column : table.columns) line += fmt::format(",{}_{}", column.name, column.unit);
  out << line << '\n';
  const std::size_t angles = table.angle.values.size();
  for (std::size_t p = 0; p < table.position_count(); ++p) {
    std::string prefix;
    std::size_t rest = p;  // the last position axis runs fastest
    std::vector<double> coords(table.position_axes.size());
    for (std::size_t a = table.position_axes.size(); a-- > 0;) {
      const auto n = table.position_axes[a].values.size();
      coords[a] = table.position_axes[a].values[rest % n];
      rest /= n;
    }
    for (double c : coords) prefix += fmt::format("{},", c);
    for (std::size_t j = 0; j < angles; ++j)
      for (int k = 0; k < table.chambers; ++k) {
        line = fmt::format("{}{},{}", prefix, table.angle.values[j], k);
        for (const Column& column : table.columns)
          line += fmt::format(",{}", column.data[table.index(p, j, k)]);
        out << line << '\n';
      }
  }
}

}  // namespace gerosim::table
