// Engine speed on the peers' cases, measured as they measure LAMMPS and LIGGGHTS (peers/run.sh
// timing): settle, open the orifice, run untimed steps, then time a run of steps of discharge.
// Prints one line per case and thread count:
//   case=standard threads=1 ns_per_particle_step=41.7 rss_bytes_per_bead=850
// ns_per_particle_step = wall time / (steps × beads), not multiplied by the thread count.
// --cases=paper-point (not in the default set: it is a whole run) times one flow-rate point as
// `siloflow run` makes it with its defaults, phase by phase:
//   case=paper-point threads=2 wall_s=... settle_s=... discharge_s=... steps=... settle_steps=...
// --cases=paper-flowing (not in the default set either) times 0.02 s of that point's discharge
// once the flow is established, from a state it makes once (some 7 minutes on 2 threads) and
// keeps in --settled-cache, one for each skin. The cache's files are named by the engine version
// too, so that a new fill or a new rounding is never timed from an older engine's beds. --skin=D
// (the neighbour-list skin in bead diameters) holds for every case.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "core/dem/lattice_fill.h"
#include "core/dem/simulation.h"
#include "core/measure/exit_line_probe.h"
#include "core/measure/flow_rate_probe.h"
#include "core/protocol/discharge.h"

namespace {

using namespace siloflow;

struct Case {
  std::string name;
  double width_cm;
  std::int64_t beads;
  std::int64_t settle_steps;
  std::int64_t warm_steps;
  std::int64_t timed_steps;
};

long rss_bytes() {
  std::ifstream status("/proc/self/status");
  std::string line;
  while (std::getline(status, line)) {
    if (line.rfind("VmRSS:", 0) == 0) return std::atol(line.c_str() + 6) * 1024L;
  }
  return 0;
}

std::vector<std::string> split(const std::string& s) {
  std::vector<std::string> out;
  std::stringstream in(s);
  for (std::string item; std::getline(in, item, ',');) out.push_back(item);
  return out;
}

// The settled bed, from the cache folder when an earlier run left it there (settling the standard
// bed takes minutes and is not what is timed).
bool load_settled(const std::string& path, std::vector<dem::BeadState>& beads) {
  std::ifstream in(path, std::ios::binary);
  std::uint64_t n = 0;
  if (!in.read(reinterpret_cast<char*>(&n), sizeof n)) return false;
  beads.resize(n);
  return static_cast<bool>(
      in.read(reinterpret_cast<char*>(beads.data()), std::streamsize(n * sizeof(dem::BeadState))));
}

void save_settled(const std::string& path, const std::vector<dem::BeadState>& beads) {
  std::ofstream out(path, std::ios::binary);
  const std::uint64_t n = beads.size();
  out.write(reinterpret_cast<const char*>(&n), sizeof n);
  out.write(reinterpret_cast<const char*>(beads.data()),
            std::streamsize(n * sizeof(dem::BeadState)));
}

void run_case(const Case& c, const std::vector<int>& thread_counts, bool probes,
              const std::string& cache, double skin_over_d) {
  dem::SimulationConfig config;
  if (skin_over_d > 0.0) config.numerics.skin_over_d = skin_over_d;
  config.silo.width_cm = c.width_cm;
  config.silo.orifice_radius_cm = 1.0;
  dem::FillSpec fill;
  fill.bead_count = c.beads;
  fill.seed = 12345;
  std::vector<dem::BeadState> settled;
  const std::string cached = cache.empty()
                                 ? ""
                                 : cache + "/" + c.name + "-" + std::to_string(c.settle_steps) +
                                       "-engine" SILOFLOW_ENGINE_VERSION ".beads";
  if (!cached.empty() && load_settled(cached, settled)) {
    std::fprintf(stderr, "# %s: %zu settled beads from %s\n", c.name.c_str(), settled.size(),
                 cached.c_str());
  } else {
    dem::Simulation sim(config, dem::hexagonal_fill(config, fill), thread_counts.back());
    sim.advance(c.settle_steps);
    settled = sim.beads();
    std::fprintf(stderr, "# %s: %zu beads settled for %lld steps, KE %.3g erg\n", c.name.c_str(),
                 settled.size(), static_cast<long long>(c.settle_steps), sim.kinetic_energy_erg());
    if (!cached.empty()) save_settled(cached, settled);
  }
  for (int threads : thread_counts) {
    dem::Simulation sim(config, settled, threads);
    sim.set_orifice_open(true);
    sim.advance(c.warm_steps);
    const std::int64_t rebuilds0 = sim.neighbour_rebuilds();
    const auto t0 = std::chrono::steady_clock::now();
    if (probes) {
      // As the run protocol drives it in the measurement window: chunks of one frame interval
      // (1 ms), crossings to the flow-rate and exit-line probes, one φ frame per chunk.
      measure::FlowRateProbe flow({80, 5, 64}, sim.constants().mass_g);
      measure::ExitLineProbe exit_line({}, config.silo.orifice_radius_cm,
                                       config.material.diameter_cm);
      const std::int64_t frame = std::llround(1e-3 / sim.time_step_s());
      for (std::int64_t done = 0; done < c.timed_steps; done += frame) {
        sim.advance(std::min(frame, c.timed_steps - done));
        const auto crossings = sim.take_crossings();
        flow.add(crossings);
        exit_line.add_crossings(crossings);
        exit_line.add_frame(sim.centres_near_exit(0.5 * config.material.diameter_cm));
      }
    } else {
      sim.advance(c.timed_steps);
    }
    const double seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    const double beads = static_cast<double>(sim.bead_count());
    std::printf("case=%s threads=%d%s ns_per_particle_step=%.1f rss_bytes_per_bead=%.0f\n",
                c.name.c_str(), threads, probes ? " probes=on" : "",
                1e9 * seconds / (static_cast<double>(c.timed_steps) * beads),
                static_cast<double>(rss_bytes()) / beads);
    std::fprintf(
        stderr,
        "#   %d threads: %.3f s, %.3f ms/step, %lld rebuilds, %.2f pairs/bead, engine %.0f "
        "B/bead\n",
        threads, seconds, 1e3 * seconds / static_cast<double>(c.timed_steps),
        static_cast<long long>(sim.neighbour_rebuilds() - rebuilds0),
        static_cast<double>(sim.neighbour_pairs()) / beads,
        static_cast<double>(sim.memory_bytes()) / beads);
    std::fflush(stdout);
  }
}

// When the bed stopped settling and the orifice opened, in wall time and steps.
class PhaseClock : public protocol::DischargeObserver {
 public:
  void on_progress(const protocol::Progress& p) override {
    if (p.phase == protocol::Phase::kSettling) {
      settled_at_ = std::chrono::steady_clock::now();
      settle_steps_ = p.steps;
    }
  }
  std::chrono::steady_clock::time_point settled_at_;
  std::int64_t settle_steps_ = 0;
};

// One point as `siloflow run` makes it with its defaults (W = 40 cm, R = 1 cm, 1.2 x 10^5 beads,
// settled until at rest or 1 s, then 5 + 64 blocks of 80 beads); `scale` shortens the settling's
// time limit and the skipped and measured blocks, for a quick look.
void run_paper_point(const std::vector<int>& thread_counts, double scale, double skin_over_d) {
  protocol::DischargeSpec spec;  // the defaults are the paper's system
  if (skin_over_d > 0.0) spec.simulation.numerics.skin_over_d = skin_over_d;
  spec.settle.max_time_s *= scale;
  spec.flow.blocks = std::max(1, static_cast<int>(std::lround(spec.flow.blocks * scale)));
  spec.flow.skip_blocks = static_cast<int>(std::lround(spec.flow.skip_blocks * scale));
  for (int threads : thread_counts) {
    PhaseClock clock;
    const auto t0 = std::chrono::steady_clock::now();
    clock.settled_at_ = t0;
    const auto r = protocol::run_discharge(spec, threads, &clock);
    const auto t1 = std::chrono::steady_clock::now();
    auto seconds = [](auto a, auto b) { return std::chrono::duration<double>(b - a).count(); };
    std::printf(
        "case=paper-point threads=%d wall_s=%.0f settle_s=%.0f discharge_s=%.0f steps=%lld "
        "settle_steps=%lld settle_ended_by=%s blocks=%d q_beads_per_s=%.0f\n",
        threads, seconds(t0, t1), seconds(t0, clock.settled_at_), seconds(clock.settled_at_, t1),
        static_cast<long long>(r.steps), static_cast<long long>(clock.settle_steps_),
        protocol::to_string(r.settle_end), spec.flow.blocks, r.flow.mean_beads_per_s);
    std::fflush(stdout);
  }
}

// The paper point's discharge once the flow is established: its state 0.15 s after the opening
// (some 1000 beads out, the rebuilds every 50-60 steps that the free-falling beads bring), made
// once and kept in the cache folder, then 0.02 s of it (kWindow_s, times --scale) timed from that
// state for each thread count, the probes and the protocol included. ns_per_particle_step counts
// the beads above the exit line.
class FlowingWindow : public protocol::DischargeObserver {
 public:
  FlowingWindow(double until_s, bool save) : until_s_(until_s), save_(save) {}
  void on_progress(const protocol::Progress& p) override {
    if (p.phase != protocol::Phase::kDischarging) return;
    const auto now = std::chrono::steady_clock::now();
    if (steps_at_start_ < 0) started_ = now, steps_at_start_ = p.steps;  // after the restore
    last_ = now, steps_ = p.steps - steps_at_start_, beads_ = p.beads_above_exit;
    done_ = p.phase_time_s >= until_s_;
  }
  bool checkpoint_due() override { return save_ && done_; }
  void on_checkpoint(protocol::Checkpoint c) override { state_ = std::move(c.state); }
  bool cancel_requested() override { return done_ && (!save_ || !state_.empty()); }

  double seconds() const { return std::chrono::duration<double>(last_ - started_).count(); }
  const double until_s_;
  const bool save_;
  bool done_ = false;
  std::string state_;
  std::chrono::steady_clock::time_point started_, last_;
  std::int64_t steps_at_start_ = -1, steps_ = 0, beads_ = 0;
};

void run_paper_flowing(const std::vector<int>& thread_counts, double scale,
                       const std::string& cache, double skin_over_d) {
  constexpr double kFlowingAt_s = 0.15, kWindow_s = 0.02;
  protocol::DischargeSpec spec;
  // The skin is part of a checkpoint's signature: each skin makes and keeps its own state.
  if (skin_over_d > 0.0) spec.simulation.numerics.skin_over_d = skin_over_d;
  const std::string name = "paper-flowing-0.15s-skin" +
                           std::to_string(spec.simulation.numerics.skin_over_d) +
                           "-engine" SILOFLOW_ENGINE_VERSION;
  const std::string path = cache.empty() ? "" : cache + "/" + name + ".state";
  std::string state;
  if (std::ifstream in(path, std::ios::binary); !path.empty() && in) {
    state.assign(std::istreambuf_iterator<char>(in), {});
  } else {
    FlowingWindow make(kFlowingAt_s, true);
    protocol::run_discharge(spec, thread_counts.back(), &make);
    state = make.state_;
    if (!path.empty()) std::ofstream(path, std::ios::binary) << state;
    std::fprintf(stderr, "# paper-flowing: state at %.2f s after the opening made\n", kFlowingAt_s);
  }
  for (int threads : thread_counts) {
    FlowingWindow window(kFlowingAt_s + kWindow_s * scale, false);
    protocol::run_discharge(spec, threads, &window, state);
    if (window.steps_ <= 0) {
      // The window is timed between two progress reports: a shorter one has nothing to time.
      std::fprintf(stderr, "paper-flowing: a window of %g s (--scale=%g) is too short to time\n",
                   kWindow_s * scale, scale);
      std::exit(2);
    }
    const double beads = static_cast<double>(window.beads_);
    std::printf("case=paper-flowing threads=%d ns_per_particle_step=%.1f rss_bytes_per_bead=%.0f\n",
                threads, 1e9 * window.seconds() / (static_cast<double>(window.steps_) * beads),
                static_cast<double>(rss_bytes()) / beads);
    std::fprintf(stderr, "#   %d threads: %lld steps in %.2f s\n", threads,
                 static_cast<long long>(window.steps_), window.seconds());
    std::fflush(stdout);
  }
}

}  // namespace

int main(int argc, char** argv) {
  std::string cases = "standard,large,paper", threads = "1,2";
  double scale = 1.0;
  std::string scale_text = "1";
  bool probes = false;
  std::string cache;
  double skin = 0.0;  // the engine's default
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a.rfind("--cases=", 0) == 0) {
      cases = a.substr(8);
    } else if (a.rfind("--threads=", 0) == 0) {
      threads = a.substr(10);
    } else if (a == "--probes") {
      probes = true;  // time the engine with the flow-rate and exit-line probes attached
    } else if (a.rfind("--settled-cache=", 0) == 0) {
      cache = a.substr(16);  // a folder: keep and reuse the settled beds between runs
    } else if (a.rfind("--skin=", 0) == 0) {
      skin = std::atof(a.c_str() + 7);  // Verlet skin in bead diameters, for tuning
    } else if (a.rfind("--scale=", 0) == 0) {
      scale_text = a.substr(8);
      scale = std::atof(scale_text.c_str());  // fraction of every step count, for a quick look
    } else {
      std::fprintf(stderr,
                   "usage: bench_engine [--cases=standard,large,paper,paper-point,paper-flowing] "
                   "[--threads=1,2] [--scale=1] [--probes] [--settled-cache=DIR] [--skin=D]\n");
      return 2;
    }
  }
  if (!(scale > 0.0 && std::isfinite(scale))) {
    std::fprintf(stderr, "--scale must be a positive number, got '%s'\n", scale_text.c_str());
    return 2;
  }
  auto steps = [&](double n) { return static_cast<std::int64_t>(n * scale) + 1; };
  // The peers' settling: 150000 steps for the standard bed, 30000 for the large one.
  const std::vector<Case> all = {
      {"standard", 10.0, 7979, steps(150000), steps(5000), steps(10000)},
      {"large", 20.0, 35748, steps(30000), steps(2000), steps(5000)},
      {"paper", 40.0, 120000, steps(20000), steps(2000), steps(5000)},
  };
  std::vector<int> thread_counts;
  for (const auto& t : split(threads)) {
    const int n = std::atoi(t.c_str());
    if (n < 1) {
      std::fprintf(stderr, "--threads takes counts of at least 1, got '%s'\n", t.c_str());
      return 2;
    }
    thread_counts.push_back(n);
  }
  for (const auto& name : split(cases)) {
    if (name == "paper-point") {
      run_paper_point(thread_counts, scale, skin);
      continue;
    }
    if (name == "paper-flowing") {
      run_paper_flowing(thread_counts, scale, cache, skin);
      continue;
    }
    bool found = false;
    for (const auto& c : all) {
      if (c.name == name) run_case(c, thread_counts, probes, cache, skin), found = true;
    }
    if (!found) {
      std::fprintf(stderr,
                   "unknown case '%s' (standard, large, paper, paper-point, paper-flowing)\n",
                   name.c_str());
      return 2;
    }
  }
  return 0;
}
