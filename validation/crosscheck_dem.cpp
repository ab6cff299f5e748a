// Our side of the sub-model cross-checks (validation/README.md): runs one small case of
// validation/submodel_cases.hpp and prints its series as CSV on stdout, or writes the case meshes
// as ASCII STL for the LIGGGHTS inputs, or the collapsing column's start positions as a LIGGGHTS
// include file.
//
//   crosscheck_dem turntable cdt|sds|none      crosscheck_dem crossing
//   vertex|edge|vertex_stick|edge_stick crosscheck_dem corner flush|inset          crosscheck_dem
//   rolling cdt|sds|none crosscheck_dem column cdt|sds|none SEED    crosscheck_dem meshes DIR
//   crosscheck_dem column-start SEED FILE      crosscheck_dem junction AUGER_STL
//   crosscheck_dem jkr-column GAMMA SEED edem|lammps T_END DT   (the cohesive column, jkr-column/)
#include <cstdio>
#include <cstdlib>
#include <string>

#include "validation/submodel_cases.hpp"

namespace {

using namespace auger::validation;

int usage(const char* why) {
  std::fprintf(stderr,
               "crosscheck_dem: %s\nusage: crosscheck_dem turntable|rolling cdt|sds|none | "
               "crossing vertex|edge|vertex_stick|edge_stick | corner "
               "flush|inset | column cdt|sds|none SEED | jkr-column GAMMA SEED edem|lammps T_END "
               "DT | column-start SEED FILE | junction AUGER_STL | meshes DIR\n",
               why);
  return 2;
}

bool parse_rolling(const std::string& s, Rolling& r) {
  if (s == "cdt")
    r = Rolling::cdt;
  else if (s == "sds")
    r = Rolling::sds;
  else if (s == "none")
    r = Rolling::none;
  else
    return false;
  return true;
}

void print(const Series& s) {
  for (std::size_t k = 0; k < s.columns.size(); ++k)
    std::printf("%s%s", k ? "," : "", s.columns[k].c_str());
  std::printf("\n");
  for (const auto& row : s.rows) {
    for (std::size_t k = 0; k < row.size(); ++k) std::printf("%s%.10g", k ? "," : "", row[k]);
    std::printf("\n");
  }
}

// Column geometry of the cross-check (7 × 7 × 8 = 392 spheres).
constexpr int kColumnSide = 7, kColumnLayers = 8;

}  // namespace

int main(int argc, char** argv) {
  if (argc < 3) return usage("missing arguments");
  const std::string what = argv[1], arg = argv[2];
  try {
    Rolling r{};
    if (what == "turntable" || what == "rolling") {
      if (!parse_rolling(arg, r))
        return usage(("rolling law '" + arg + "': expected cdt, sds or none").c_str());
      print(what == "turntable" ? turntable(r) : rolling_on_wall(r));
    } else if (what == "crossing") {
      for (const CrossingPath& p : crossing_paths())
        if (arg == p.name) {
          print(crossing(p.y_m, p.start_x_m, p.travel_m, p.speed_m_s));
          return 0;
        }
      return usage(
          ("crossing '" + arg + "': expected vertex, edge, vertex_stick or edge_stick").c_str());
    } else if (what == "corner") {
      if (arg != "flush" && arg != "inset")
        return usage(("corner '" + arg + "': expected flush or inset").c_str());
      print(corner_press(arg == "flush" ? 0.0 : -5.0e-4));
    } else if (what == "junction") {
      // arg: the auger STL; prints per azimuth the centre, the two normals and our force
      const auto auger = auger::meshes::read_stl(arg);
      std::printf(
          "phi_rad,cx_m,cy_m,cz_m,shaft_gap_m,flight_gap_m,nsx,nsy,nsz,nfx,nfy,nfz,fx_n,fy_n,fz_"
          "n\n");
      for (double phi : junction_angles()) {
        const JunctionPoint j = junction_point(auger, phi);
        const auto f = junction_force(auger, j.centre);
        std::printf(
            "%.3f,%.12g,%.12g,%.12g,%.4g,%.4g,%.6f,%.6f,%.6f,%.6f,%.6f,%.6f,%.10g,%.10g,%.10g\n",
            phi, j.centre.x(), j.centre.y(), j.centre.z(), j.shaft_gap_m, j.flight_gap_m,
            j.shaft_normal.x(), j.shaft_normal.y(), j.shaft_normal.z(), j.flight_normal.x(),
            j.flight_normal.y(), j.flight_normal.z(), f.x(), f.y(), f.z());
      }
    } else if (what == "column") {
      if (!parse_rolling(arg, r))
        return usage(("rolling law '" + arg + "': expected cdt, sds or none").c_str());
      if (argc < 4) return usage("column needs a SEED");
      print(column_collapse(r, kColumnSide, kColumnLayers, std::strtoull(argv[3], nullptr, 10)));
    } else if (what == "jkr-column") {
      // arg: γ (J/m²); then SEED, the break rule (edem|lammps), the end time and the step (s)
      if (argc < 7) return usage("jkr-column needs GAMMA SEED edem|lammps T_END DT");
      const std::string brk = argv[4];
      if (brk != "edem" && brk != "lammps")
        return usage(("break rule '" + brk + "': expected edem or lammps").c_str());
      char* end = nullptr;
      const double gamma = std::strtod(arg.c_str(), &end), t_end = std::strtod(argv[5], nullptr),
                   dt = std::strtod(argv[6], nullptr);
      if (*end != '\0' || !(gamma >= 0) || !(t_end > 0) || !(dt > 0))
        return usage("jkr-column: GAMMA >= 0, T_END > 0, DT > 0");
      print(
          cohesive_column(gamma, brk == "lammps", std::strtoull(argv[3], nullptr, 10), t_end, dt));
    } else if (what == "column-start") {
      if (argc < 4) return usage("column-start needs SEED FILE");
      std::FILE* f = std::fopen(argv[3], "w");
      if (!f) return usage((std::string("cannot write ") + argv[3]).c_str());
      std::fprintf(f,
                   "# the collapsing column's start positions (crosscheck_dem column-start %s)\n",
                   argv[2]);
      for (const auto& x :
           column_positions(kColumnSide, kColumnLayers, std::strtoull(argv[2], nullptr, 10)))
        std::fprintf(f, "create_atoms 1 single %.12g %.12g %.12g units box\n", x.x(), x.y(), x.z());
      std::fclose(f);
    } else if (what == "meshes") {
      write_ascii_stl(arg + "/fan_square.stl", fan_square(0.02));
      write_ascii_stl(arg + "/corner_flush.stl", corner(0.0));
      write_ascii_stl(arg + "/corner_inset.stl", corner(-5.0e-4));
      write_ascii_stl(arg + "/plate.stl", plate(0.05, 0.01));
    } else {
      return usage(("unknown case '" + what + "'").c_str());
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "crosscheck_dem: %s\n", e.what());
    return 1;
  }
  return 0;
}
