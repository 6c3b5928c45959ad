// libFuzzer: the binary table reader and what the apps do with any table it accepts.
#include <sstream>

#include "fuzz_common.hpp"
#include "gerosim/table/table.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const auto path = gerosim::fuzz::write_input(data, size, "fuzz.gtb");
  gerosim::fuzz::expect_clean([&] {
    const gerosim::table::Table t = gerosim::table::read_table(path);
    std::ostringstream csv;
    gerosim::table::write_csv(csv, t);
    (void)gerosim::table::nominal_position(t);
  });
  return 0;
}
