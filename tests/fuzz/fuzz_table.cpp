// libFuzzer: the binary table reader and what the apps do with any table it accepts.
#include <sstream>

#include "fuzz_common.hpp"
#include "gerosim/solver/pump_model.hpp"
#include "gerosim/table/table.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const auto path = gerosim::fuzz::write_input(data, size, "fuzz.gtb");
  gerosim::fuzz::expect_clean([&] {
    const gerosim::table::Table t = gerosim::table::read_table(path);
    std::ostringstream csv;
    gerosim::table::write_csv(csv, t);
    (void)gerosim::table::nominal_position(t);
    // The solver's view, and the lateral films' networks when the table has them.
    const gerosim::solver::GeometryModel model(t);
    if (model.has_face_films()) {
      const gerosim::solver::FaceFilms films = model.face_films(20e-6, 20e-6, 0.02);
      std::vector<double> p(static_cast<std::size_t>(model.chambers()), 2e5), into(p.size());
      for (double angle : {0.0, 1.7, -3.0, 1e6}) {
        (void)films.flows(angle, p.data(), 1e5, 11e5, 1e5, 100.0, into.data());
        (void)films.loads(angle, p.data(), 1e5, 11e5, 1e5, 100.0);
      }
    }
  });
  return 0;
}
