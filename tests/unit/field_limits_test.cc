// Field sizes are checked before a request does any work: the first field past its limit is named
// with its path, its size and the limit; opaque bytes (a checkpoint) are never limited.
#include "wire/field_limits.h"

#include <gtest/gtest.h>

#include "siloflow/v1/siloflow.pb.h"

namespace siloflow::wire {
namespace {

TEST(FieldLimits, NamesTheFirstOversizedStringWithItsPathSizeAndLimit) {
  v1::JobRef ref;
  ref.set_job_id(std::string(10 << 20, '7'));  // the 10 MB job_id that stalled a connection
  const auto e = oversized_field(ref, kRequestLimits);
  ASSERT_TRUE(e);
  EXPECT_EQ(*e, "job_id: 10485760 bytes, more than the limit of 1024");

  v1::FitRequest fit;
  fit.mutable_selection()->set_owner(std::string(1025, 'x'));
  EXPECT_EQ(oversized_field(fit, kRequestLimits).value_or(""),
            "selection.owner: 1025 bytes, more than the limit of 1024");
  fit.mutable_selection()->set_owner(std::string(1024, 'x'));  // at the limit: accepted
  EXPECT_FALSE(oversized_field(fit, kRequestLimits));
}

TEST(FieldLimits, CountsRepeatedFieldsAndLooksInsideTheirMessages) {
  v1::SweepRequest sweep;
  for (int i = 0; i <= kRequestLimits.max_repeated; ++i) sweep.add_seeds(i);
  EXPECT_EQ(oversized_field(sweep, kRequestLimits).value_or(""),
            "seeds: 10001 elements, more than the limit of 10000");

  v1::SyncRequest sync;
  sync.set_worker_id("w1");
  for (int i = 0; i < 4; ++i) sync.add_executing()->set_lease_id("lease");
  sync.mutable_executing(3)->set_lease_id(std::string(5000, 'L'));
  EXPECT_EQ(oversized_field(sync, kRequestLimits).value_or(""),
            "executing[3].lease_id: 5000 bytes, more than the limit of 1024");
}

TEST(FieldLimits, LeavesBytesAlone) {
  v1::ResultChunk chunk;
  chunk.mutable_checkpoint()->set_state(std::string(1 << 20, '\0'));  // a checkpoint's state
  EXPECT_FALSE(oversized_field(chunk, kUploadLimits));
  chunk.set_failure(std::string(kUploadLimits.max_string_bytes + 1, 'f'));
  EXPECT_TRUE(oversized_field(chunk, kUploadLimits));
}

}  // namespace
}  // namespace siloflow::wire
