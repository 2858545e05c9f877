// The largest message the server and its workers exchange: a checkpoint of a paper-scale bed
// (1.2e5 beads, their contacts and the probes) is some 40 MB, past gRPC's default of 4 MB.
#pragma once

namespace siloflow::wire {

inline constexpr int kMaxMessageBytes = 512 * 1024 * 1024;

}  // namespace siloflow::wire
