// libFuzzer: the efficiency map's resume journal, one line of JSON per point (efficiency_map.hpp).
#include <string>

#include "fuzz_common.hpp"
#include "gerosim/solver/efficiency_map.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string line(reinterpret_cast<const char*>(data), size);
  gerosim::fuzz::expect_clean([&] {
    const gerosim::solver::MapRow row = gerosim::solver::map_row_from_json(line);
    (void)gerosim::solver::map_row_json(row);
  });
  return 0;
}
