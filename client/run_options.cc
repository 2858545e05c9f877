#include "client/run_options.h"

#include <map>
#include <sstream>

#include "client/units.h"
#include "core/protocol/parameter_limits.h"

namespace siloflow::cli {
namespace {

// An option's help with the range its parameter may take (core/protocol/parameter_limits.h).
std::string in_range(const std::string& help, const char* field) {
  return help + "; range " + protocol::range_text(protocol::parameter_limit(field));
}

}  // namespace

void RunOptions::add_to(CLI::App& c) {
  c.add_option("--width", width, in_range("Silo width W (default 40cm)", "width_cm"))
      ->group("Silo");
  c.add_option(
       "--radius", radius,
       in_range("Orifice radius R, the orifice is |x| < R (default 1cm)", "orifice_radius_cm"))
      ->group("Silo");
  c.add_option(
       "--beta", beta,
       in_range("Hopper angle from the horizontal in degrees, 0 = flat silo", "hopper_angle_deg"))
      ->group("Silo");
  c.add_option("--gap", gap, in_range("Plate gap (default 1.10d)", "gap_over_d"))->group("Silo");
  c.add_option("--wall-friction", wall_friction,
               in_range("Bead-plate friction mu_w (default 0.23)", "plate_friction"))
      ->group("Silo");
  c.add_option("--diameter", diameter, in_range("Bead diameter d (default 0.1cm)", "diameter_cm"))
      ->group("Beads");
  c.add_option("--density", density,
               in_range("Bead density in g/cm^3 (default 7.52)", "density_g_cm3"))
      ->group("Beads");
  c.add_option("--friction", friction,
               in_range("Bead-bead and bead-wall friction mu (default 0.25)", "friction"))
      ->group("Beads");
  c.add_option("--stiffness", stiffness,
               in_range("Normal stiffness k_n in g/s^2 (default 1.94e6)", "normal_stiffness_g_s2"))
      ->group("Beads");
  c.add_option("--restitution", restitution,
               in_range("Bead-bead restitution e_n (default 0.9)", "restitution"))
      ->group("Beads");
  c.add_option("--stiffness-ratio", stiffness_ratio,
               in_range("k_s/k_n (default 2/7)", "tangential_stiffness_ratio"))
      ->group("Beads");
  c.add_option("--damping-ratio", damping_ratio,
               in_range("gamma_n/gamma_s (default 3)", "damping_ratio"))
      ->group("Beads");
  c.add_option("--beads", beads,
               in_range("Number of beads in the fill (default 120000)", "bead_count"))
      ->group("Fill");
  c.add_option("--fill-height", fill_height,
               in_range("Fill every lattice site up to this height instead", "fill_height_cm"))
      ->group("Fill");
  c.add_option("--seed", seed, "Random seed of the initial velocities and reinjection")
      ->group("Fill");
  c.add_flag("--reinject", reinject, "Put beads that fall out back on top (steady state)")
      ->group("Protocol");
  c.add_option(
       "--settle-energy", settle_energy,
       in_range("Settled when the kinetic energy per bead falls below this, in erg (default 1e-7)",
                "settle_energy_per_bead_erg"))
      ->group("Protocol");
  c.add_option("--settle-speed", settle_speed,
               in_range("Settled only once the fastest bead is slower than this too, in cm/s "
                        "(default: not checked)",
                        "settle_max_bead_speed_cm_s"))
      ->group("Protocol");
  c.add_option("--settle-time", settle_time,
               in_range("Longest settling time (default 1s)", "settle_max_time_s"))
      ->group("Protocol");
  c.add_option(
       "--max-time", max_time,
       in_range("Longest discharge after the opening (default 30s)", "max_discharge_time_s"))
      ->group("Protocol");
  c.add_option("--clog-time", clog_time,
               in_range("Clogged when no bead crosses the exit for this long (default 0.5s)",
                        "clog_time_s"))
      ->group("Protocol");
  c.add_option("--removal-depth", removal_depth,
               in_range("Beads below -depth leave (default 20d)", "removal_depth_over_d"))
      ->group("Protocol");
  c.add_option("--blocks", blocks,
               in_range("Flow-rate blocks averaged into Q (default 64)", "blocks"))
      ->group("Flow rate");
  c.add_option("--block-size", block_size,
               in_range("Beads per flow-rate block (default 80)", "beads_per_block"))
      ->group("Flow rate");
  c.add_option("--skip-blocks", skip_blocks,
               in_range("Transient blocks skipped (default 5)", "skip_blocks"))
      ->group("Flow rate");
  c.add_option("--profile-bins", profile_bins,
               in_range("Bins of v_z(x), v_x(x) across the orifice (20)", "profile_bins"))
      ->group("Profiles");
  c.add_option("--frame-interval", frame_interval,
               in_range("Time between solid-fraction frames at the exit line (default 1ms)",
                        "frame_interval_s"))
      ->group("Profiles");
  c.add_option(
       "--snapshot-every", snapshot_every,
       in_range("Write an OVITO-readable LAMMPS dump this often during the discharge (e.g. 0.05s)",
                "snapshot_every_s"))
      ->group("Snapshots");
  c.add_option("--snapshot-dir", snapshot_dir, "Folder for the snapshots and walls.vtk")
      ->group("Snapshots");
  c.add_option("--dt", dt, in_range("Time step (default t_c/50)", "time_step_s"))
      ->group("Numerics");
  c.add_option("--skin", skin, in_range("Neighbour-list skin (default 0.35d)", "skin_over_d"))
      ->group("Numerics");
  c.add_option("--max-overlap", max_overlap,
               in_range("Overlap that counts as a failure (default 0.1d)", "max_overlap_over_d"))
      ->group("Numerics");
}

namespace {

// Canonical field names (ParameterError::field) → the option a user typed.
const std::map<std::string, std::string>& option_of_field() {
  static const std::map<std::string, std::string> m = {
      {"width_cm", "--width"},
      {"orifice_radius_cm", "--radius"},
      {"hopper_angle_deg", "--beta"},
      {"gap_over_d", "--gap"},
      {"plate_friction", "--wall-friction"},
      {"friction", "--friction"},
      {"diameter_cm", "--diameter"},
      {"density_g_cm3", "--density"},
      {"normal_stiffness_g_s2", "--stiffness"},
      {"restitution", "--restitution"},
      {"tangential_stiffness_ratio", "--stiffness-ratio"},
      {"damping_ratio", "--damping-ratio"},
      {"time_step_s", "--dt"},
      {"skin_over_d", "--skin"},
      {"max_overlap_over_d", "--max-overlap"},
      {"removal_depth_over_d", "--removal-depth"},
      {"bead_count", "--beads"},
      {"fill_height_cm", "--fill-height"},
      {"settle_energy_per_bead_erg", "--settle-energy"},
      {"settle_max_bead_speed_cm_s", "--settle-speed"},
      {"settle_max_time_s", "--settle-time"},
      {"max_discharge_time_s", "--max-time"},
      {"clog_time_s", "--clog-time"},
      {"beads_per_block", "--block-size"},
      {"skip_blocks", "--skip-blocks"},
      {"blocks", "--blocks"},
      {"profile_bins", "--profile-bins"},
      {"frame_interval_s", "--frame-interval"},
      {"snapshot_every_s", "--snapshot-every"},
  };
  return m;
}

}  // namespace

protocol::DischargeSpec RunOptions::resolve() const {
  protocol::DischargeSpec spec;
  auto& m = spec.simulation.material;
  auto& s = spec.simulation.silo;
  auto& n = spec.simulation.numerics;
  auto num = [](const std::string& text, const char* option, double& out) {
    if (!text.empty()) out = parse_number(text, option);
  };
  // The diameter first: other lengths may be given in diameters.
  if (!diameter.empty()) m.diameter_cm = parse_length(diameter, "--diameter").cm(0.1);
  const double d = m.diameter_cm;
  num(density, "--density", m.density_g_cm3);
  num(stiffness, "--stiffness", m.normal_stiffness_g_s2);
  num(restitution, "--restitution", m.restitution);
  num(friction, "--friction", m.friction);
  num(wall_friction, "--wall-friction", m.plate_friction);
  num(stiffness_ratio, "--stiffness-ratio", m.tangential_stiffness_ratio);
  num(damping_ratio, "--damping-ratio", m.damping_ratio);
  if (!width.empty()) s.width_cm = parse_length(width, "--width").cm(d);
  if (!radius.empty()) s.orifice_radius_cm = parse_length(radius, "--radius").cm(d);
  if (!beta.empty()) s.hopper_angle_deg = parse_angle_deg(beta, "--beta");
  if (!gap.empty()) s.gap_over_d = parse_length(gap, "--gap").diameters(d);
  if (!dt.empty()) n.time_step_s = parse_time_s(dt, "--dt");
  if (!dt.empty() && !(n.time_step_s > 0.0)) {
    throw UsageError("--dt: time_step_s must be in (0, t_c/10] s, got " + dt);
  }
  if (!skin.empty()) n.skin_over_d = parse_length(skin, "--skin").diameters(d);
  if (!removal_depth.empty()) {
    n.removal_depth_over_d = parse_length(removal_depth, "--removal-depth").diameters(d);
  }
  if (!max_overlap.empty())
    n.max_overlap_over_d = parse_length(max_overlap, "--max-overlap").diameters(d);
  n.reinject = reinject;
  spec.simulation.seed = seed;
  spec.fill.seed = seed;
  spec.fill.bead_count = beads;
  if (!fill_height.empty()) {
    spec.fill.fill_height_cm = parse_length(fill_height, "--fill-height").cm(d);
    if (!(spec.fill.fill_height_cm > 0.0)) {
      throw UsageError(
          "--fill-height: fill_height_cm must be positive (leave it out to fill by "
          "--beads), got " +
          fill_height);
    }
  }
  num(settle_energy, "--settle-energy", spec.settle.kinetic_energy_per_bead_erg);
  num(settle_speed, "--settle-speed", spec.settle.max_bead_speed_cm_s);
  if (!settle_speed.empty() && !(spec.settle.max_bead_speed_cm_s > 0.0)) {
    throw UsageError(
        "--settle-speed: settle_max_bead_speed_cm_s must be positive (leave it out not to check "
        "the fastest bead), got " +
        settle_speed);
  }
  if (!settle_time.empty()) spec.settle.max_time_s = parse_time_s(settle_time, "--settle-time");
  if (!max_time.empty()) spec.limits.max_time_s = parse_time_s(max_time, "--max-time");
  if (!clog_time.empty()) spec.limits.clog_time_s = parse_time_s(clog_time, "--clog-time");
  spec.flow.blocks = blocks;
  spec.flow.beads_per_block = block_size;
  spec.flow.skip_blocks = skip_blocks;
  spec.profiles.velocity_bins = profile_bins;
  if (!frame_interval.empty()) {
    spec.profiles.frame_interval_s = parse_time_s(frame_interval, "--frame-interval");
  }
  if (!snapshot_every.empty()) {
    spec.snapshots.every_s = parse_time_s(snapshot_every, "--snapshot-every");
    if (snapshot_dir.empty()) {
      throw UsageError("--snapshot-every: needs --snapshot-dir DIR, the folder for the frames");
    }
  }
  spec.snapshots.directory = snapshot_dir;

  const auto errors = protocol::validate(spec);
  if (!errors.empty()) {
    const auto& e = errors.front();
    const auto it = option_of_field().find(e.field);
    const std::string option = it == option_of_field().end() ? e.field : it->second;
    throw UsageError(option + ": " + e.message());
  }
  return spec;
}

}  // namespace siloflow::cli
