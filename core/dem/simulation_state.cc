// The engine's checkpoint: everything a step reads that earlier steps wrote. What a step rebuilds
// before reading it (the predicted velocities, the pair forces, the cell grid, the rebuild
// scratch) is left out; the reverse pair lists are derived from the list on restore.
#include <algorithm>

#include "core/dem/simulation_impl.h"
#include "core/dem/state_codec.h"

namespace siloflow::dem {

using namespace detail;

namespace {

constexpr std::uint32_t kStateMagic = 0x53464c57;  // "SFLW"
constexpr std::uint32_t kStateVersion = 3;

}  // namespace

// The report of the last drift (reduced over the threads), which decides the next call's first
// step (Impl::lagged_flags), and whether its displacement is from the list's positions.
std::pair<DriftReport, bool> Simulation::Impl::last_drift() const {
  const std::uint64_t drifts = scratch[0].drifts;
  if (drifts == 0) return {DriftReport{}, false};
  return {drift_report(drifts - 1), static_cast<std::int64_t>(drifts - 1) > list_drift};
}

// The last drift's report on every thread, as though each had made it; the list's drift before it
// or at it.
void Simulation::Impl::set_last_drift(const DriftReport& report, bool after_list) {
  const std::uint64_t drifts = std::max<std::uint64_t>(scratch[0].drifts, 1);
  for (std::size_t t = 0; t < scratch.size(); ++t) {
    ThreadScratch& ts = scratch[t];
    ts.drifts = drifts;
    ts.reports[(drifts - 1) % kReportRing] = report;
    reported[t].raise(drifts);
  }
  list_drift = static_cast<std::int64_t>(drifts) - (after_list ? 2 : 1);
}

// The derived quantities that must agree for a state to mean the same thing in another run.
std::vector<double> Simulation::Impl::configuration_signature() const {
  return {dt,
          gap_cm,
          x_limit,
          skin_cm,
          removal_z,
          c.mass_g,
          c.radius_cm,
          config.silo.orifice_radius_cm,
          config.silo.hopper_angle_deg,
          config.numerics.reinject ? 1.0 : 0.0};
}

void Simulation::save_state(StateWriter& out) const {
  const Impl& s = *impl_;
  out.put(kStateMagic);
  out.put(kStateVersion);
  out.put_vector(s.configuration_signature());
  out.put(s.open);
  out.put(s.walls_changed);
  out.put(s.rebuild_needed);
  out.put(s.walls_top);
  out.put(s.step);
  out.put(s.time);
  out.put(s.next_id);
  out.put(s.rebuilds);
  out.put(s.removed);
  out.put(s.reinjected);
  out.put(s.last_max_overlap);
  const auto [last, after_list] = s.last_drift();
  out.put(last.max_displacement2);
  out.put(last.max_speed2);
  out.put(last.max_overlap);
  out.put(last.bead_failed);
  out.put(after_list);
  out.put(s.insertion_z);
  out.put(s.rng.state());
  out.put_vector(s.id);
  out.put_vector(s.crossed);
  // The positions, which live in the motion records, as the three arrays they were saved as.
  for (double MotionState::*axis : {&MotionState::x, &MotionState::y, &MotionState::z}) {
    std::vector<double> position(s.n);
    for (std::size_t i = 0; i < s.n; ++i) position[i] = s.motion[i].*axis;
    out.put_vector(position);
  }
  for (auto* f : const_cast<Impl&>(s).per_bead_doubles()) out.put_vector(*f);
  out.put_vector(s.wall_seg);
  out.put_vector(s.wall_xi);
  out.put_vector(s.pair_offset);
  out.put_vector(s.pairs.partner);
  for (const auto& spring : s.pairs.spring) out.put_vector(spring);
  out.put_vector(s.crossings);
}

void Simulation::restore_state(StateReader& in) {
  Impl& s = *impl_;
  if (in.get<std::uint32_t>() != kStateMagic) StateReader::fail("not an engine state");
  if (in.get<std::uint32_t>() != kStateVersion) {
    StateReader::fail("written by another engine version");
  }
  if (in.get_vector<double>() != s.configuration_signature()) {
    throw CheckpointError("checkpoint was saved by a run with another configuration");
  }
  s.open = in.get<bool>();
  s.walls_changed = in.get<bool>();
  s.rebuild_needed = in.get<bool>();
  s.walls_top = in.get<double>();
  s.step = in.get<std::int64_t>();
  s.time = in.get<double>();
  s.next_id = in.get<std::int64_t>();
  s.rebuilds = in.get<std::int64_t>();
  s.removed = in.get<std::int64_t>();
  s.reinjected = in.get<std::int64_t>();
  s.last_max_overlap = in.get<double>();
  DriftReport last;
  last.max_displacement2 = in.get<double>();
  last.max_speed2 = in.get<double>();
  last.max_overlap = in.get<double>();
  last.bead_failed = in.get<bool>();
  const bool after_list = in.get<bool>();
  s.insertion_z = in.get<double>();
  s.rng.set_state(in.get<std::array<std::uint64_t, 4>>());
  s.id = in.get_vector<std::int64_t>();
  s.n = s.id.size();
  s.split_evenly();
  s.crossed = in.get_vector<std::uint8_t>();
  std::array<std::vector<double>, 3> position;
  for (auto& axis : position) axis = in.get_vector<double>();
  for (auto* f : s.per_bead_doubles()) *f = in.get_vector<double>();
  s.wall_seg = in.get_vector<std::int8_t>();
  s.wall_xi = in.get_vector<double>();
  s.pair_offset = in.get_vector<std::uint32_t>();
  auto partner = in.get_vector<std::uint32_t>();
  std::array<std::vector<double>, 3> springs;
  for (auto& spring : springs) spring = in.get_vector<double>();
  s.crossings = in.get_vector<ExitCrossing>();

  // Sizes that must agree, so that no later step reads past an array.
  const std::size_t n = s.n, np = partner.size();
  bool consistent = s.crossed.size() == n && s.wall_seg.size() == n * kWallSlots &&
                    s.wall_xi.size() == n * kWallSlots * 3 && s.pair_offset.size() == n + 1 &&
                    s.pair_offset.back() == np && springs[0].size() == np &&
                    springs[1].size() == np && springs[2].size() == np;
  for (auto* f : s.per_bead_doubles()) consistent = consistent && f->size() == n;
  for (const auto& axis : position) consistent = consistent && axis.size() == n;
  for (std::size_t i = 0; consistent && i < n; ++i) {
    consistent = s.pair_offset[i] <= s.pair_offset[i + 1];
  }
  // A half list: each pair's partner comes after its owner (lay_out_pair_loads relies on it).
  for (std::size_t i = 0; consistent && i < n; ++i) {
    for (std::size_t p = s.pair_offset[i]; consistent && p < s.pair_offset[i + 1]; ++p) {
      consistent = partner[p] > i && partner[p] < n;
    }
  }
  s.walls = build_walls(s.config.silo, s.open, s.walls_top);
  for (std::size_t k = 0; consistent && k < s.wall_seg.size(); ++k) {
    consistent = s.wall_seg[k] < static_cast<int>(s.walls.size());
  }
  if (!consistent || !in.at_end()) StateReader::fail("its arrays do not fit together");

  s.pairs.resize(np);
  s.pairs.partner = std::move(partner);
  for (int a = 0; a < 3; ++a) s.pairs.spring[a] = std::move(springs[a]);
  for (std::size_t i = 0; i < n; ++i) {
    std::fill(s.pairs.owner.begin() + s.pair_offset[i],
              s.pairs.owner.begin() + s.pair_offset[i + 1], static_cast<std::uint32_t>(i));
  }
  s.motion.assign(n, MotionState{});  // the velocities: the first drift's
  for (std::size_t i = 0; i < n; ++i) {
    s.motion[i].x = position[0][i], s.motion[i].y = position[1][i], s.motion[i].z = position[2][i];
  }
  s.team.run([&s](int tid) { s.lay_out_pair_loads(tid); });
  s.wall_overflow = false;
  for (ThreadScratch& ts : s.scratch) ts.pending.clear();  // a call's last sweep completes them
  s.set_last_drift(last, after_list);
}

}  // namespace siloflow::dem
