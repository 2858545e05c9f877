#include "core/measure/snapshot_writer.h"

#include <algorithm>
#include <cstdio>
#include <memory>
#include <stdexcept>

namespace siloflow::measure {
namespace {

using File = std::unique_ptr<std::FILE, int (*)(std::FILE*)>;

File open_for_writing(const std::string& path) {
  File f(std::fopen(path.c_str(), "w"), &std::fclose);
  if (!f) throw std::runtime_error("cannot write snapshot file " + path);
  return f;
}

const char* kind_name(dem::WallKind k) {
  switch (k) {
    case dem::WallKind::kFloor:
      return "floor";
    case dem::WallKind::kHopper:
      return "hopper";
    case dem::WallKind::kSide:
      return "side";
    case dem::WallKind::kLid:
      return "lid";
  }
  return "wall";
}

}  // namespace

void write_lammps_dump(const std::string& path, const SnapshotFrame& frame) {
  File f = open_for_writing(path);
  const auto& beads = *frame.beads;
  double zlo = 0.0, zhi = 1.0;
  for (const auto& b : beads) zlo = std::min(zlo, b.z), zhi = std::max(zhi, b.z);
  std::fprintf(f.get(), "ITEM: TIMESTEP\n%lld\n", static_cast<long long>(frame.step));
  std::fprintf(f.get(), "ITEM: TIME\n%.9g\n", frame.time_s);
  std::fprintf(f.get(), "ITEM: NUMBER OF ATOMS\n%zu\n", beads.size());
  std::fprintf(f.get(), "ITEM: BOX BOUNDS ff ff ff\n%.9g %.9g\n%.9g %.9g\n%.9g %.9g\n",
               -0.5 * frame.width_cm, 0.5 * frame.width_cm, 0.0, frame.gap_cm,
               zlo - frame.bead_radius_cm, zhi + frame.bead_radius_cm);
  // `type` as LAMMPS's granular dumps write it (1: a bead), which readers such as ASE require.
  std::fprintf(f.get(), "ITEM: ATOMS id type radius x y z vx vy vz omegax omegay omegaz\n");
  for (const auto& b : beads) {
    std::fprintf(f.get(), "%lld 1 %.6g %.9g %.9g %.9g %.9g %.9g %.9g %.9g %.9g %.9g\n",
                 static_cast<long long>(b.id), frame.bead_radius_cm, b.x, b.y, b.z, b.vx, b.vy,
                 b.vz, b.wx, b.wy, b.wz);
  }
  if (std::ferror(f.get())) throw std::runtime_error("error writing snapshot file " + path);
}

void write_walls(const std::string& directory, const std::vector<dem::WallSegment>& walls,
                 double gap_cm) {
  {
    File f = open_for_writing(directory + "/walls.vtk");
    std::fprintf(f.get(), "# vtk DataFile Version 3.0\nsiloflow walls (cm)\nASCII\n");
    std::fprintf(f.get(), "DATASET POLYDATA\nPOINTS %zu double\n", 4 * walls.size());
    for (const auto& w : walls) {
      std::fprintf(f.get(), "%.9g 0 %.9g\n%.9g 0 %.9g\n%.9g %.9g %.9g\n%.9g %.9g %.9g\n", w.ax_cm,
                   w.az_cm, w.bx_cm, w.bz_cm, w.bx_cm, gap_cm, w.bz_cm, w.ax_cm, gap_cm, w.az_cm);
    }
    std::fprintf(f.get(), "POLYGONS %zu %zu\n", walls.size(), 5 * walls.size());
    for (std::size_t i = 0; i < walls.size(); ++i) {
      std::fprintf(f.get(), "4 %zu %zu %zu %zu\n", 4 * i, 4 * i + 1, 4 * i + 2, 4 * i + 3);
    }
  }
  File f = open_for_writing(directory + "/walls.csv");
  std::fprintf(f.get(), "kind,ax_cm,az_cm,bx_cm,bz_cm\n");
  for (const auto& w : walls) {
    std::fprintf(f.get(), "%s,%.9g,%.9g,%.9g,%.9g\n", kind_name(w.kind), w.ax_cm, w.az_cm, w.bx_cm,
                 w.bz_cm);
  }
}

}  // namespace siloflow::measure
