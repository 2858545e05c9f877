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
  double points = 1.0;
  for (int n : {sweep.hopper_angle_deg_size(), sweep.orifice_radius_cm_size(),
                sweep.gap_over_d_size(), sweep.plate_friction_size(), sweep.seeds_size()}) {
    points *= n > 0 ? n : 1;
  }
  require(std::isfinite(points), "a sweep's size is finite");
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
    case 0: {
      v1::JobSpec spec;
      if (!spec.ParseFromArray(body, length)) return 0;
      if (wire::oversized_field(spec, wire::kRequestLimits)) return 0;
      check_spec(spec);
      break;
    }
    case 1: {
      v1::SweepRequest sweep;
      if (!sweep.ParseFromArray(body, length)) return 0;
      if (wire::oversized_field(sweep, wire::kRequestLimits)) return 0;
      check_sweep(sweep);
      break;
    }
    case 2: {
      v1::QueryRunsRequest query;
      if (!query.ParseFromArray(body, length)) return 0;
      (void)wire::oversized_field(query, wire::kRequestLimits);
      break;
    }
    default: {
      v1::ResultChunk chunk;
      if (!chunk.ParseFromArray(body, length)) return 0;
      (void)wire::oversized_field(chunk, wire::kUploadLimits);
      break;
    }
  }
  return 0;
}
