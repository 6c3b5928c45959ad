// libFuzzer: one CAD reader (GEROSIM_FUZZ_EXTENSION: ".txt", ".stl", ".dxf" or ".step"), then
// loop picking for every role and the rotor-outline checks.
#include <cstdlib>

#include "fuzz_common.hpp"
#include "gerosim/geometry/cad_io.hpp"

// STEP is read in a child process with a time limit (120 s by default): a mutated file that keeps
// OpenCASCADE's parser busy must end as an error well inside the fuzzer's 20 s per input.
extern "C" int LLVMFuzzerInitialize(int*, char***) {
  setenv("GEROSIM_STEP_TIME_LIMIT_S", "4", 0);
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace gerosim::geometry;
  const auto path = gerosim::fuzz::write_input(data, size, std::string("fuzz") + GEROSIM_FUZZ_EXTENSION);
  gerosim::fuzz::expect_clean([&] {
    const auto loops = read_cad_loops(path);
    for (LoopRole role : {LoopRole::rotor_outline, LoopRole::rotor_working, LoopRole::port})
      gerosim::fuzz::expect_clean([&] {
        Profile p = validated(pick_loop(loops, role, std::nullopt, path.string()), "rotor");
        (void)tidy_rotor_outline(p, "rotor");
      });
  });
  return 0;
}
