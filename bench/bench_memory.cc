// The machine's side of the engine's limit (bench/RESULTS.md): how fast this machine streams memory
// with one and two threads, and how long a load waits at each working-set size, so that the
// engine's bytes per particle-step can be set against them; and whether a second engine thread
// shares the first one's floating-point units. Prints one line per measurement:
//   memory stream threads=1 triad_gb_s=34.1 read_gb_s=24.9
//   memory latency working_set_kib=1024 ns_per_load=9.4
//   cores fp_throughput threads=2 seconds=1.02
// The last runs the same loop on one thread, then on two at once (the time is the slower
// thread's): two threads of one SMT core share its floating-point units and take twice as long,
// two cores do not. Triad: a = b + 3c over three 128 MiB arrays (24 bytes moved per element,
// write-allocate not counted); read: the sum of two of them. Latency: a chase through the cache
// lines of the working set in a random cyclic order. Best of five rounds (three for the cores).
#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <numeric>
#include <random>
#include <thread>
#include <vector>

namespace {

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

// Runs body(first, last) on `threads` threads over [0, n), and returns the wall time.
template <typename Body>
double timed_split(int threads, std::size_t n, Body body) {
  const auto t0 = std::chrono::steady_clock::now();
  std::vector<std::thread> team;
  for (int t = 0; t < threads; ++t) {
    team.emplace_back([&, t] { body(n * t / threads, n * (t + 1) / threads); });
  }
  for (auto& member : team) member.join();
  return seconds_since(t0);
}

// Four-wide vectors and four sums in the read, so that the loads, not the additions' latency, set
// its pace.
using Four = double __attribute__((vector_size(32)));

void stream(int threads) {
  const std::size_t n = std::size_t{1} << 24;  // 128 MiB per array: far past any cache
  std::vector<double> a(n, 1.0), b(n, 2.0), c(n, 3.0);
  std::vector<double> partial(static_cast<std::size_t>(threads));
  const auto triad_part = [&](std::size_t lo, std::size_t hi) {
    for (std::size_t i = lo; i < hi; ++i) a[i] = b[i] + 3.0 * c[i];
  };
  const auto read_part = [&](std::size_t lo, std::size_t hi) {
    Four sum[4] = {};
    for (std::size_t i = lo; i + 16 <= hi; i += 16) {
      for (std::size_t k = 0; k < 4; ++k) {
        Four x, y;
        std::memcpy(&x, &b[i + 4 * k], sizeof x);
        std::memcpy(&y, &c[i + 4 * k], sizeof y);
        sum[k] += x + y;
      }
    }
    const Four total = (sum[0] + sum[1]) + (sum[2] + sum[3]);
    partial[lo * static_cast<std::size_t>(threads) / n] = total[0] + total[1] + total[2] + total[3];
  };
  double triad = 1e30, read = 1e30;
  for (int round = 0; round < 5; ++round) {
    triad = std::min(triad, timed_split(threads, n, triad_part));
    read = std::min(read, timed_split(threads, n, read_part));
  }
  std::printf("memory stream threads=%d triad_gb_s=%.1f read_gb_s=%.1f\n", threads,
              24.0 * static_cast<double>(n) / triad / 1e9,
              16.0 * static_cast<double>(n) / read / 1e9);
  std::fprintf(stderr, "# checksum %g\n",
               std::accumulate(partial.begin(), partial.end(), a[n / 2]));
}

void latency(std::size_t kib) {
  constexpr std::size_t kLine = 64 / sizeof(std::size_t);  // entries per cache line
  const std::size_t lines = kib * 1024 / 64;
  std::vector<std::size_t> order(lines), next(lines * kLine);
  std::iota(order.begin(), order.end(), std::size_t{0});
  std::shuffle(order.begin() + 1, order.end(), std::mt19937(1));
  for (std::size_t k = 0; k < lines; ++k) next[order[k] * kLine] = order[(k + 1) % lines] * kLine;
  const std::size_t loads = 20'000'000;
  double best = 1e30;
  std::size_t at = 0;
  for (int round = 0; round < 5; ++round) {
    const auto t0 = std::chrono::steady_clock::now();
    for (std::size_t k = 0; k < loads; ++k) at = next[at];
    best = std::min(best, seconds_since(t0));
  }
  std::printf("memory latency working_set_kib=%zu ns_per_load=%.1f\n", kib,
              1e9 * best / static_cast<double>(loads));
  std::fprintf(stderr, "# end of chase %zu\n", at);
}

// Each of `threads` threads runs work() at once, started together; the slowest one's time.
template <typename Work>
double timed_each(int threads, Work work) {
  std::atomic<int> ready{0};
  std::vector<double> took(static_cast<std::size_t>(threads));
  std::vector<std::thread> team;
  for (int t = 0; t < threads; ++t) {
    team.emplace_back([&, t] {
      ready.fetch_add(1);
      while (ready.load() < threads) {
      }
      const auto t0 = std::chrono::steady_clock::now();
      work(t);
      took[static_cast<std::size_t>(t)] = seconds_since(t0);
    });
  }
  for (auto& member : team) member.join();
  return *std::max_element(took.begin(), took.end());
}

// Independent chains of two-wide multiply-add held in registers (the baseline's registers are two
// doubles wide, and GCC keeps wider generic vectors, or an array of them, on the stack): bound by
// the floating-point units' throughput, not by a latency or memory.
using Two = double __attribute__((vector_size(16)));

void fp_throughput(int threads) {
  constexpr long kTurns = 200'000'000;
  std::vector<double> sink(static_cast<std::size_t>(threads));
  const auto chains = [&](int t) {
    const Two one = Two{} + 1.0, m = Two{} + 0.9999999, c = Two{} + 1e-7;
    Two a0 = one, a1 = one + 1e-9, a2 = one + 2e-9, a3 = one + 3e-9;
    Two a4 = one + 4e-9, a5 = one + 5e-9, a6 = one + 6e-9, a7 = one + 7e-9;
    for (long i = 0; i < kTurns; ++i) {
      a0 = a0 * m + c, a1 = a1 * m + c, a2 = a2 * m + c, a3 = a3 * m + c;
      a4 = a4 * m + c, a5 = a5 * m + c, a6 = a6 * m + c, a7 = a7 * m + c;
    }
    const Two total = ((a0 + a1) + (a2 + a3)) + ((a4 + a5) + (a6 + a7));
    sink[static_cast<std::size_t>(t)] = total[0] + total[1];
  };
  double best = 1e30;
  for (int round = 0; round < 3; ++round) best = std::min(best, timed_each(threads, chains));
  std::printf("cores fp_throughput threads=%d seconds=%.3f\n", threads, best);
  std::fprintf(stderr, "# checksum %g\n", std::accumulate(sink.begin(), sink.end(), 0.0));
}

}  // namespace

int main() {
  for (int threads : {1, 2}) stream(threads);
  for (std::size_t kib : {32, 256, 1024, 4096, 16384, 65536}) latency(kib);
  for (int threads : {1, 2}) fp_throughput(threads);
  return 0;
}
