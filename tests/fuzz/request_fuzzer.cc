// libFuzzer over what the server does with a request before any work: the field-size check, the
// spec's validation, its cost, and its canonical form (the job key). The first byte picks the
// message, the rest is its serialized form. Beyond crashes and sanitizer reports it checks the
// properties the server relies on:
// - a spec that validates has a finite, positive cost, so the cost limit can refuse it;
// - canonicalisation is idempotent: the resolved spec (every field set, as stored) validates and
//   has the same job key, so twins are found whatever the submitter left unset;
// - a sweep's size is known from its list lengths before anything is built.
// Run: build-fuzz/tests/fuzz/request_fuzzer -max_total_time=60 -timeout=5 (see deploy/test.sh).
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>

#include <google/protobuf/stubs/logging.h>

#include "siloflow/v1/siloflow.pb.h"
#include "wire/field_limits.h"
#include "wire/job_key.h"
#include "wire/spec_convert.h"

namespace {

using namespace siloflow;

void require(bool holds, const char* what) {
  if (holds) return;
  std::fprintf(stderr, "request_fuzzer: property broken: %s\n", what);
  std::abort();
}

void check_spec(const v1::JobSpec& spec) {
  if (!wire::validate(spec).empty()) return;
  const wire::JobCost cost = wire::job_cost(spec);
  require(std::isfinite(cost.bead_steps()) && cost.beads >= 1.0 && cost.steps > 0.0,
          "a valid spec has a finite, positive cost");
  const auto discharge = wire::to_discharge_spec(spec);
  const v1::JobSpec resolved = wire::to_job_spec(discharge, spec.threads());
  require(wire::validate(resolved).empty(), "the resolved form of a valid spec is valid");
  const std::string key = wire::job_key(discharge);
  require(wire::job_key(wire::to_discharge_spec(resolved)) == key,
          "resolving a spec keeps its job key");
  require(!wire::canonical_parameters(resolved).empty(), "canonical parameters are written");
}

void check_sweep(const v1::SweepRequest& sweep) {
  const double points = wire::sweep_size(sweep);
  require(std::isfinite(points) && points >= 1.0, "a sweep's size is finite and at least 1");
  check_spec(sweep.base());
  // The base with the first value of each axis, as the first job of the product.
  v1::JobSpec first = sweep.base();
  if (sweep.hopper_angle_deg_size() > 0) first.set_hopper_angle_deg(sweep.hopper_angle_deg(0));
  if (sweep.orifice_radius_cm_size() > 0) first.set_orifice_radius_cm(sweep.orifice_radius_cm(0));
  if (sweep.gap_over_d_size() > 0) first.set_gap_over_d(sweep.gap_over_d(0));
  if (sweep.plate_friction_size() > 0) first.set_plate_friction(sweep.plate_friction(0));
  if (sweep.seeds_size() > 0) first.set_seed(sweep.seeds(0));
  check_spec(first);
}

// The bytes as a `Message`, through the server's field-size check, then `check` on what passes
// it, as the server would go on only with a request within its limits.
template <typename Message>
void fuzz_message(const void* bytes, int length, const wire::FieldLimits& limits,
                  void (*check)(const Message&) = nullptr) {
  Message message;
  if (!message.ParseFromArray(bytes, length)) return;
  if (wire::oversized_field(message, limits)) return;
  if (check) check(message);
}

}  // namespace

// Most inputs are not valid messages; protobuf's log line for each would only be noise.
extern "C" int LLVMFuzzerInitialize(int*, char***) {
  google::protobuf::SetLogHandler(nullptr);
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size < 1) return 0;
  const void* body = data + 1;
  const int length = static_cast<int>(size - 1);
  switch (data[0] % 4) {
    case 0:
      fuzz_message<v1::JobSpec>(body, length, wire::kRequestLimits, check_spec);
      break;
    case 1:
      fuzz_message<v1::SweepRequest>(body, length, wire::kRequestLimits, check_sweep);
      break;
    case 2:
      fuzz_message<v1::QueryRunsRequest>(body, length, wire::kRequestLimits);
      break;
    default:
      fuzz_message<v1::ResultChunk>(body, length, wire::kUploadLimits);
      break;
  }
  return 0;
}
