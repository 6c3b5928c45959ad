// gerosim-geom: geometry of a gerotor from CAD files or parameters; audit, table build, export
// and pictures. Commands and exit codes: docs/cli-gerosim-geom.md, docs/exit-codes.md.
#include <fmt/format.h>

#include <cmath>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>
#include <numbers>
#include <optional>

#include "gerosim/core/atomic_file.hpp"
#include "gerosim/core/folder_lock.hpp"
#include "gerosim/core/ranges.hpp"
#include "gerosim/core/error.hpp"
#include "gerosim/geometry/audit.hpp"
#include "gerosim/geometry/cad_io.hpp"
#include "gerosim/geometry/case_file.hpp"
#include "gerosim/geometry/generated_pump.hpp"
#include "gerosim/geometry/generator.hpp"
#include "gerosim/geometry/port_plate.hpp"
#include "gerosim/geometry/table_build.hpp"
#include "gerosim/table/table.hpp"
#include "run_app.hpp"

namespace gerosim::apps {
namespace {
// Loads a case and says on stderr what "auto" axes and rotations found, before anything can fail.
gerosim::geometry::Case load_case_noting(const std::string& path, const std::vector<std::string>& settings = {}) {
  gerosim::TomlOverrides overrides;
  for (const std::string& s : settings) overrides.push_back(gerosim::parse_override(s));
  gerosim::geometry::Case c = gerosim::geometry::load_case(path, overrides);
  for (const auto& line : c.found_placements) std::cerr << fmt::format("{}: found {}\n", path, line);
  for (const auto& line : c.warnings) std::cerr << fmt::format("gerosim-geom: warning: {}\n", line);
  return c;
}
}  // namespace

namespace {

namespace fs = std::filesystem;
using namespace gerosim::geometry;


class Generate : public Command {
public:
  CLI::App* declare(CLI::App& app) override {
    auto* c = app.add_subcommand("generate", "write a parametric gerotor (TXT, STL, DXF), kidneys designed from it, and its "
                                             "case and operating files");
    c->add_option("-o,--output", folder_, "output folder")->required();
    c->add_option("--name", o_.name, "file name prefix")->capture_default_str();
    c->add_option("--inner-teeth", p_.inner_teeth, "z_i (outer rotor has z_i + 1)")->capture_default_str();
    auto* e = c->add_option("--eccentricity-mm", p_.eccentricity_mm, "e")->capture_default_str();
    auto* r = c->add_option("--arc-radius-mm", p_.arc_radius_mm, "r, outer tooth arc radius")->capture_default_str();
    auto* R = c->add_option("--arc-centre-radius-mm", p_.arc_centre_radius_mm, "R, radius of the arc centres")->capture_default_str();
    // The same rotors as a trochoid designer describes them (all three, instead of e, R and r).
    auto* r2 = c->add_option("--rolling-circle-radius-mm", trochoid_.rolling_circle_radius_mm,
                             "trochoid description: r2, the rolling circle (R = z_o r2)");
    auto* k = c->add_option("--curtate-ratio", trochoid_.curtate_ratio, "trochoid description: K = e / r2, below 1");
    auto* cutter = c->add_option("--cutter-radius-mm", trochoid_.cutter_radius_mm, "trochoid description: the cutter circle (r)");
    for (CLI::Option* t : {r2, k, cutter}) {
      t->excludes(e)->excludes(r)->excludes(R);
      for (CLI::Option* other : {r2, k, cutter})
        if (other != t) t->needs(other);
    }
    trochoid_given_ = r2;
    c->add_option("--root-radius-mm", p_.root_radius_mm, "R_root, outer pocket radius")->capture_default_str();
    c->add_option("--width-mm", p_.width_mm, "b, rotor width (STL extrusion)")->capture_default_str();
    c->add_option("--tip-clearance-mm", p_.tip_clearance_mm, "c_tip")->capture_default_str();
    c->add_option("--root-fillet-mm", p_.root_fillet_mm, "outer pocket corners rounded with this radius (0: sharp)")
        ->capture_default_str();
    c->add_option("--tip-fillet-mm", p_.tip_fillet_mm, "inner lobes rounded to at least this radius (0: as generated)")
        ->capture_default_str();
    c->add_option("--resolution-mm", p_.resolution_mm, "rotor point spacing")->capture_default_str();
    c->add_option("--port-resolution-mm", o_.port_resolution_mm, "port point spacing")->capture_default_str();
    c->add_option("--outer-diameter-mm", o_.outer_diameter_mm, "outer rotor outside diameter (0: 3 x the root radius)")
        ->capture_default_str();
    c->add_option("--bore-diameter-mm", o_.bore_diameter_mm,
                  "inner rotor bore diameter (-1: 60 % of the valley circle; 0: none)")->capture_default_str();
    for (const PortTimingField& f : port_timing_fields())
      c->add_option("--" + dashed(f.key), o_.timing.*f.value, fmt::format("port designer: {} (docs/port-plate.md)", f.key))
          ->capture_default_str();
    return c;
  }
  void validate() override {
    if (trochoid_given_->count() > 0) trochoid_.apply_to(p_);
    p_.check();
    // The prefix names files inside -o: a path ("../../x") would write elsewhere.
    if (o_.name.empty() || o_.name == "." || o_.name == ".." || o_.name.find_first_of("/\\") != std::string::npos ||
        o_.name.find('\0') != std::string::npos || o_.name.size() > 100)
      throw InputError(fmt::format("--name '{}': expected a plain file-name prefix (no folders, at most 100 characters); "
                                   "the files go into -o {}",
                                   o_.name, folder_));
    GerotorParameters ports = p_;
    ports.resolution_mm = o_.port_resolution_mm;
    try {
      ports.check();  // the same point cap as the rotors'
    } catch (const InputError& e) {
      throw InputError(fmt::format("--port-resolution-mm {}: {}", o_.port_resolution_mm, e.what()));
    }
    GeneratedPumpOptions check = o_;
    resolve_diameters(p_, generate_rotors(p_), check);
  }
  void execute() override {
    const GeneratedPump pump = write_generated_pump(p_, o_, folder_);
    for (const std::string& note : pump.plate.notes) std::cerr << "gerosim-geom generate: port plate: " << note << '\n';
    std::cerr << fmt::format(
        "wrote {}_{{inner,outer}}.{{txt,stl,dxf}}, {}_{{suction,delivery}}.txt (kidneys designed from the rotors: suction "
        "{:.2f}..{:.2f} deg, delivery {:.2f}..{:.2f} deg), {}.toml and {}_operating.toml to {} (outer diameter {} mm, "
        "bore {} mm)\nnext: gerosim-geom build {} -o {}.gtb && gerosim-solve run {}.gtb -c {}\n",
        o_.name, o_.name, pump.plate.suction_opens_deg, pump.plate.suction_closes_deg, pump.plate.delivery_opens_deg,
        pump.plate.delivery_closes_deg, o_.name, o_.name, folder_, pump.outer_diameter_mm, pump.bore_diameter_mm,
        pump.case_file.string(), (fs::path(folder_) / o_.name).string(), (fs::path(folder_) / o_.name).string(),
        pump.operating_file.string());
  }

private:
  static std::string dashed(std::string key) {
    std::replace(key.begin(), key.end(), '_', '-');
    return key;
  }
  GerotorParameters p_;
  TrochoidDescription trochoid_;
  CLI::Option* trochoid_given_ = nullptr;
  std::string folder_;
  GeneratedPumpOptions o_;
};

class Build : public Command {
public:
  CLI::App* declare(CLI::App& app) override {
    auto* c = app.add_subcommand("build", "compute the geometry table of a case over one outer-rotor revolution");
    c->add_option("case", case_, "case file (TOML)")->required();
    c->add_option("-o,--output", output_, "table file to write")->required();
    c->add_option("--angle-steps", steps_, "override the case's angle steps");
    c->add_option("-j,--threads", threads_, "worker threads (0: all cores)")->capture_default_str();
    c->add_flag("--quiet", quiet_, "no progress on stderr");
    c->add_option("--set", settings_, "KEY=VALUE over the case file (repeatable), e.g. placement.eccentricity_mm=2.6");
    return c;
  }
  void validate() override {
    if (steps_ && (*steps_ < 16 || *steps_ > 100000))
      throw InputError(fmt::format("--angle-steps {} is out of range: expected 16 to 100000", *steps_));
    if (threads_ < 0) throw InputError(fmt::format("--threads {} must be >= 0", threads_));
  }
  void execute() override {
    const Case c = load_case_noting(case_, settings_);
    BuildOptions options;
    options.angle_steps = steps_.value_or(c.angle_steps);
    options.threads = threads_;
    if (!quiet_) options.progress = [](int done, int total) { print_progress("build: table angles", done, total); };
    const table::Table table = build_case_table(c, options, "gerosim-geom build", [this](const std::string& warning) {
      if (!quiet_) std::cerr << fmt::format("gerosim-geom: warning: {}\n", warning);
    });
    table::write_table(output_, table);
    if (!quiet_) std::cerr << fmt::format("wrote {} ({} angles x {} chambers x {} positions, {} columns)\n", output_,
                                          table.angle.values.size(), table.chambers, table.position_count(), table.columns.size());
  }

private:
  std::string case_, output_;
  std::vector<std::string> settings_;
  std::optional<int> steps_;
  int threads_ = 0;
  bool quiet_ = false;
};

class AuditCommand : public Command {
public:
  CLI::App* declare(CLI::App& app) override {
    auto* c = app.add_subcommand("audit", "check a case: profiles, seals, volumes, displacement, port timing");
    c->add_option("case", case_, "case file (TOML)")->required();
    c->add_option("--table", table_, "use this table instead of computing the geometry");
    c->add_option("--angle-steps", steps_, "override the case's angle steps");
    c->add_option("--plots", plots_, "folder for features.svg and rotors.svg");
    c->add_flag("--json", json_, "print the audit as JSON on stdout");
    c->add_flag("--strict", strict_, "exit non-zero on warnings too (timing faults, volume jumps, unequal chambers, ...)");
    c->add_option("--delivery-pressure-bar", conditions_.delivery_pressure_bar,
                  "delivery pressure of the trapped-chamber estimate [bar gauge]")->capture_default_str();
    c->add_option("--bulk-modulus-bar", conditions_.bulk_modulus_bar, "bulk modulus of that estimate [bar]")->capture_default_str();
    c->add_option("-j,--threads", threads_, "worker threads (0: all cores)");
    return c;
  }
  void validate() override {
    if (steps_ && (*steps_ < 16 || *steps_ > 100000))
      throw InputError(fmt::format("--angle-steps {} is out of range: expected 16 to 100000", *steps_));
    if (threads_ < 0) throw InputError(fmt::format("--threads {} must be >= 0", threads_));
  }
  void execute() override {
    const Case c = load_case_noting(case_);
    const Pump pump(c.design);
    table::Table table;
    if (table_.empty()) {
      BuildOptions options;
      options.angle_steps = steps_.value_or(c.angle_steps);
      options.threads = threads_;
      options.progress = [](int done, int total) { print_progress("audit: table angles", done, total); };
      table = build_table(pump, options);
    } else {
      table = table::read_table(table_);
      check_table_belongs_to(table, c, table_);
      table = table::nominal_position(table);
    }
    const Audit audit = audit_table(table);
    const auto intervals = connection_intervals(table, conditions_);
    if (json_) {
      nlohmann::json j = nlohmann::json::parse(audit_json(audit, &pump, c.found_placements));
      j["timing"] = nlohmann::json::parse(connection_intervals_json(intervals, conditions_));
      if (c.port_plate) j["port_plate"] = nlohmann::json::parse(port_plate_json(*c.port_plate));
      std::cout << j.dump(2) << '\n';
    } else {
      std::cout << audit_text(audit, c.found_placements) << connection_intervals_text(intervals, 0);
    }
    std::cout.flush();
    const auto count = [&](const char* severity) {
      return std::count_if(audit.findings.begin(), audit.findings.end(), [&](const Finding& f) { return f.severity == severity; });
    };
    if (audit.has_errors() || (strict_ && audit.has_warnings()))
      throw GeometryError(fmt::format("{}: the audit found {} error(s) and {} warning(s){}; see its findings", case_,
                                      count("error"), count("warning"), audit.has_errors() ? "" : " (--strict)"));
    if (!plots_.empty()) {
      write_feature_plots(fs::path(plots_) / "features.svg", table);
      write_rotor_pictures(fs::path(plots_) / "rotors.svg", pump, c.name);
      write_timing_chart(fs::path(plots_) / "timing.svg", table, conditions_, 0, c.name);
      std::cerr << fmt::format("wrote {}/features.svg, {}/rotors.svg and {}/timing.svg\n", plots_, plots_, plots_);
    }
  }

private:
  std::string case_, table_, plots_;
  TimingConditions conditions_;
  bool strict_ = false;
  std::optional<int> steps_;
  bool json_ = false;
  int threads_ = 0;
};

// Designs the kidneys from the rotors: port files, the plate's report, a case that uses it, and
// the timing chart and rotor pictures of the designed pump.
class Ports : public Command {
public:
  CLI::App* declare(CLI::App& app) override {
    auto* c = app.add_subcommand("ports", "design suction and delivery kidneys from the rotors and a port timing");
    c->add_option("case", case_, "case file (TOML); its ports are replaced")->required();
    c->add_option("-o,--output", folder_, "output folder")->required();
    c->add_option("--land-tdc-deg", land_tdc_, "trapped interval at minimum volume [shaft deg]");
    c->add_option("--land-bdc-deg", land_bdc_, "trapped interval at maximum volume [shaft deg]");
    c->add_option("--precompression-deg", pre_, "maximum volume to delivery opening [shaft deg]");
    c->add_option("--predecompression-deg", pre_de_, "minimum volume to suction opening [shaft deg]");
    c->add_option("--min-land-width-mm", land_width_, "narrowest material between the kidneys [mm]");
    c->add_option("--inner-margin-mm", inner_margin_, "kidney inside the inner-rotor root circle by [mm]");
    c->add_option("--outer-margin-mm", outer_margin_, "kidney inside the outer-rotor root circle by [mm]");
    c->add_option("--end-radius-mm", end_radius_, "fillet radius of the kidney ends' corners [mm]");
    c->add_option("--delivery-pressure-bar", conditions_.delivery_pressure_bar, "for the trapped-pressure estimate [bar gauge]")
        ->capture_default_str();
    c->add_option("--angle-steps", steps_, "angles of the check table (default: the case's)");
    c->add_option("-j,--threads", threads_, "worker threads (0: all cores)")->capture_default_str();
    return c;
  }
  void execute() override {
    const Case c = load_case_noting(case_);
    const FolderLock lock(folder_, fmt::format("gerosim-geom ports -o {}", folder_));
    PortTiming t = c.port_plate ? c.port_plate->timing : PortTiming{};
    for (auto [value, field] : {std::pair{land_tdc_, &t.land_tdc_deg}, std::pair{land_bdc_, &t.land_bdc_deg},
                                std::pair{pre_, &t.precompression_deg}, std::pair{pre_de_, &t.predecompression_deg},
                                std::pair{land_width_, &t.min_land_width_mm}, std::pair{inner_margin_, &t.inner_margin_mm},
                                std::pair{outer_margin_, &t.outer_margin_mm}, std::pair{end_radius_, &t.end_radius_mm}})
      if (value) *field = *value;
    t.check("--");
    const PortPlate plate = design_port_plate(c.design, t);
    for (const auto& note : plate.notes) std::cerr << "gerosim-geom ports: " << note << '\n';
    const Pump pump(with_port_plate(c.design, plate));
    BuildOptions options;
    options.angle_steps = steps_.value_or(c.angle_steps);
    options.threads = threads_;
    options.progress = [](int done, int total) { print_progress("ports: table angles", done, total); };
    const table::Table table = table::nominal_position(build_table(pump, options));
    const Audit audit = audit_table(table);
    const auto intervals = connection_intervals(table, conditions_);

    const fs::path f = folder_;
    ResultSet set(f, "gerosim-geom ports");
    const std::string about = fmt::format("designed by gerosim-geom ports from {}: land {} deg at TDC, {} deg at BDC, "
                                          "pre-compression {} deg, pre-decompression {} deg",
                                          case_, plate.land_tdc_deg, plate.land_bdc_deg, t.precompression_deg,
                                          t.predecompression_deg);
    write_port_plate_files(f, plate, about);
    nlohmann::json report = nlohmann::json::parse(port_plate_json(plate));
    report["audit_of_designed_plate"] = nlohmann::json::parse(audit_json(audit, nullptr));
    report["timing"] = nlohmann::json::parse(connection_intervals_json(intervals, conditions_));
    write_file_atomically(f / "ports.json", report.dump(2) + "\n");
    const std::string case_name = c.path.stem().string() + "_designed.toml";
    write_file_atomically(f / case_name, case_with_designed_ports(c, t, f));
    write_timing_chart(f / "timing.svg", table, conditions_, 0, c.name);
    write_rotor_pictures(f / "rotors.svg", pump, c.name);
    set.commit();
    std::cout << connection_intervals_text(intervals, 0);
    for (const Finding& finding : audit.findings)
      std::cout << fmt::format("{}: {} ({})\n", finding.severity, finding.message, finding.rule);
    std::cerr << fmt::format("wrote {{suction,delivery}}.{{txt,dxf}}, ports.json, {}, timing.svg and rotors.svg to {}\n",
                             case_name, folder_);
  }

private:
  std::string case_, folder_;
  std::optional<double> land_tdc_, land_bdc_, pre_, pre_de_, land_width_, inner_margin_, outer_margin_, end_radius_;
  TimingConditions conditions_;
  std::optional<int> steps_;
  int threads_ = 0;
};

class Export : public Command {
public:
  CLI::App* declare(CLI::App& app) override {
    auto* c = app.add_subcommand("export", "write a table as CSV (one row per angle and DC, units in the column names)");
    c->add_option("table", table_, "table file")->required();
    c->add_flag("--csv", csv_, "CSV output (the only format so far)");
    c->add_option("-o,--output", output_, "output file (default: stdout)");
    return c;
  }
  void validate() override {
    if (!csv_) throw InputError("export: say --csv (the only export format so far)");
  }
  void execute() override {
    const table::Table t = table::read_table(table_);
    if (output_.empty()) table::write_csv(std::cout, t);
    else write_file_atomically(output_, [&](std::ostream& out) { table::write_csv(out, t); });
  }

private:
  std::string table_, output_;
  bool csv_ = false;
};

class Plot : public Command {
public:
  CLI::App* declare(CLI::App& app) override {
    auto* c = app.add_subcommand("plot", "pictures of a case: features vs angle, rotors and chambers, VTK for ParaView");
    c->add_option("case", case_, "case file (TOML)")->required();
    c->add_option("-o,--output", folder_, "output folder")->required();
    c->add_option("--table", table_, "table of the case (computed if not given)");
    c->add_option("--dc", dc_, "chamber whose features are plotted")->capture_default_str();
    c->add_option("--vtk-frames", vtk_frames_, "angles in the VTK series (0: no VTK; at most 3600)")
        ->capture_default_str()
        ->check(CLI::Range(0, caps::vtk_frames));
    return c;
  }
  void execute() override {
    const Case c = load_case_noting(case_);
    const FolderLock lock(folder_, fmt::format("gerosim-geom plot -o {}", folder_));
    const Pump pump(c.design);
    if (dc_ < 0 || dc_ >= pump.chambers())
      throw InputError(fmt::format("--dc {} must be between 0 and {}", dc_, pump.chambers() - 1));
    table::Table table;
    if (table_.empty()) {
      table = build_table(pump, {c.angle_steps, 0, {}});
    } else {
      table = table::read_table(table_);
      check_table_belongs_to(table, c, table_);
      table = table::nominal_position(table);
    }
    const fs::path f = folder_;
    ResultSet set(f, "gerosim-geom plot");
    write_feature_plots(f / "features.svg", table, dc_);
    write_rotor_pictures(f / "rotors.svg", pump, c.name);
    if (vtk_frames_ > 0) write_vtk_series(f / "vtk", pump, vtk_frames_);
    set.commit();
    std::cerr << fmt::format("wrote {}/features.svg, {}/rotors.svg{}\n", folder_, folder_,
                             vtk_frames_ > 0 ? fmt::format(" and {} VTK frames in {}/vtk", vtk_frames_, folder_) : "");
  }

private:
  std::string case_, folder_, table_;
  int dc_ = 0, vtk_frames_ = 48;
};

// An operating file for a user's own case, sized to its pump: the step between writing a case
// for one's CAD files and a first run (docs/your-own-pump.md).
class Init : public Command {
public:
  CLI::App* declare(CLI::App& app) override {
    auto* c = app.add_subcommand("init", "write an operating file sized to a case's pump (bearing, slot, map), ready to edit and run");
    c->add_option("case", case_, "case file (TOML)")->required();
    c->add_option("-o,--output", output_, "operating file to write (default: CASE_operating.toml beside the case)");
    c->add_option("--table", table_, "the table the operating file names (default: CASE.gtb beside it)");
    c->add_flag("--force", force_, "replace an existing operating file");
    return c;
  }
  void execute() override {
    const Case c = load_case_noting(case_);
    const Pump pump(c.design);  // refuses a case that cannot make a pump before anything is written
    const fs::path case_path = case_;
    const fs::path out = output_.empty() ? case_path.parent_path() / (case_path.stem().string() + "_operating.toml") : fs::path(output_);
    if (fs::exists(out) && !force_)
      throw IoError(fmt::format("{} exists: edit it, or give --force to replace it (or -o another file)", out.string()));
    // The operating file names the table relative to itself (as gerosim-solve reads it).
    const fs::path table = table_.empty() ? fs::path(case_path.stem().string() + ".gtb") : fs::path(table_);
    const OperatingSizes sizes = operating_sizes(c, table.string());
    for (const std::string& note : sizes.notes) std::cerr << fmt::format("gerosim-geom init: note: {}\n", note);
    write_file_atomically(out, operating_text(sizes));
    std::cerr << fmt::format("wrote {} (bearing {:.1f} mm x {:.1f} mm, oil at 50 degC, 10 bar at 1000 rpm); next:\n"
                             "  gerosim-geom build {} -o {}\n  gerosim-solve run -c {} -o run/ --report\n",
                             out.string(), sizes.outer_diameter_mm, sizes.width_mm, case_, (out.parent_path() / table).string(),
                             out.string());
  }

private:
  std::string case_, output_, table_;
  bool force_ = false;
};

class Vtk : public Command {
public:
  CLI::App* declare(CLI::App& app) override {
    auto* c = app.add_subcommand("vtk", "chambers, rotors and ports for ParaView over one revolution, or over a solve's cycle "
                                        "with its chamber pressures, gas fractions and flows");
    c->add_option("case", case_, "case file (TOML)")->required();
    c->add_option("-o,--output", folder_, "output folder")->required();
    c->add_option("--solution", solution_, "a gerosim-solve run's output folder (or its time_series.csv): frames at its "
                                           "times (s) with its fields on the chambers");
    c->add_option("--frames", frames_, "frames in the series (at most 3600)")->capture_default_str()->check(CLI::Range(1, caps::vtk_frames));
    return c;
  }
  void execute() override {
    const Case c = load_case_noting(case_);
    std::optional<SolutionSeries> series;
    if (!solution_.empty()) {
      fs::path csv = solution_;
      if (fs::is_directory(csv)) csv /= "time_series.csv";
      series = read_solution_series(csv);
    }
    const FolderLock lock(folder_, fmt::format("gerosim-geom vtk -o {}", folder_));
    const Pump pump(c.design);
    ResultSet set(folder_, "gerosim-geom vtk");
    if (series) write_vtk_solution(folder_, pump, *series, frames_);
    else write_vtk_series(folder_, pump, frames_);
    set.commit();
    std::cerr << fmt::format("wrote {} frames to {}: open chambers.vtk.series, rotors.vtk.series and ports.vtk in ParaView{}\n",
                             series ? std::min<std::size_t>(series->samples.size(), frames_) : std::size_t(frames_), folder_,
                             series ? " (time in seconds)" : " (time: shaft angle in degrees)");
  }

private:
  std::string case_, folder_, solution_;
  int frames_ = 48;
};

}  // namespace
}  // namespace gerosim::apps

int main(int argc, char** argv) {
  using namespace gerosim::apps;
  std::vector<std::unique_ptr<Command>> commands;
  commands.push_back(std::make_unique<Generate>());
  commands.push_back(std::make_unique<Build>());
  commands.push_back(std::make_unique<AuditCommand>());
  commands.push_back(std::make_unique<Init>());
  commands.push_back(std::make_unique<Vtk>());
  commands.push_back(std::make_unique<Ports>());
  commands.push_back(std::make_unique<Export>());
  commands.push_back(std::make_unique<Plot>());
  return run_app(argc, argv, "gerosim-geom", "Gerotor geometry from CAD: audit, table build, export, pictures", commands);
}
