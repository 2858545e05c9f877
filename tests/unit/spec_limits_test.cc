// Every numeric field of a JobSpec walked through the values a careless or hostile client sends:
// NaN, ±inf, 0, −1, the smallest denormal, ±1e300 and its type's extremes. Each is either in the
// field's range (core/protocol/parameter_limits.h) or refused with an error that names the field,
// and none makes validation loop or allocate without bound (a width of 1e300 cm once spun the
// server's check forever: here it would hang the test until ctest's timeout).
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <limits>
#include <sstream>

#include "core/protocol/parameter_limits.h"
#include "wire/job_key.h"
#include "wire/run_report.h"
#include "wire/spec_convert.h"

namespace siloflow::wire {
namespace {

using google::protobuf::FieldDescriptor;

std::vector<double> hostile_values(const FieldDescriptor* f) {
  std::vector<double> v = {std::nan(""), INFINITY, -INFINITY,
                           0.0,          -1.0,     std::numeric_limits<double>::denorm_min(),
                           1e300,        -1e300};
  if (f->cpp_type() == FieldDescriptor::CPPTYPE_INT32) {
    v = {0.0, -1.0, double(std::numeric_limits<std::int32_t>::max()),
         double(std::numeric_limits<std::int32_t>::min())};
  } else if (f->cpp_type() == FieldDescriptor::CPPTYPE_INT64) {
    v = {0.0, -1.0, 9.2e18, -9.2e18};
  }
  return v;
}

void set_field(v1::JobSpec& spec, const FieldDescriptor* f, double value) {
  const auto* r = spec.GetReflection();
  switch (f->cpp_type()) {
    case FieldDescriptor::CPPTYPE_DOUBLE:
      r->SetDouble(&spec, f, value);
      break;
    case FieldDescriptor::CPPTYPE_INT32:
      r->SetInt32(&spec, f, static_cast<std::int32_t>(value));
      break;
    case FieldDescriptor::CPPTYPE_INT64:
      r->SetInt64(&spec, f, static_cast<std::int64_t>(value));
      break;
    default:
      FAIL() << f->name() << " is not a number field";
  }
}

// The numeric fields the limits cover: all but the seed (any 64-bit value is a seed), reinject
// (a bool) and threads (the server's, checked in its own test below).
std::vector<const FieldDescriptor*> limited_fields() {
  std::vector<const FieldDescriptor*> out;
  const auto* d = v1::JobSpec::descriptor();
  for (int i = 0; i < d->field_count(); ++i) {
    const auto* f = d->field(i);
    if (f->name() == "seed" || f->name() == "reinject" || f->name() == "threads") continue;
    out.push_back(f);
  }
  return out;
}

TEST(SpecLimits, EveryNumericFieldHasARange) {
  for (const auto* f : limited_fields()) {
    EXPECT_NO_THROW(protocol::parameter_limit(f->name())) << f->name() << " has no range";
  }
}

TEST(SpecLimits, HostileValuesAreInRangeOrRefusedByName) {
  int refused = 0;
  for (const auto* f : limited_fields()) {
    const auto& limit = protocol::parameter_limit(f->name());
    for (double value : hostile_values(f)) {
      SCOPED_TRACE(f->name() + " = " + std::to_string(value));
      v1::JobSpec spec;
      set_field(spec, f, value);
      // The value as the field holds it (an int64 field keeps 9.2e18 as an integer).
      const double held = f->cpp_type() == FieldDescriptor::CPPTYPE_INT64
                              ? double(spec.GetReflection()->GetInt64(spec, f))
                              : value;
      const auto errors = validate(spec);
      // Unset means the default; a value given as 0 is never "the default" through the API.
      const bool in_range =
          protocol::in_range(limit, held) && !(limit.zero_means_default && held == 0);
      if (in_range) continue;  // it may still break a rule between fields; not this test's matter
      ++refused;
      ASSERT_FALSE(errors.empty()) << "accepted";
      EXPECT_EQ(errors.front().field, f->name()) << errors.front().message();
      EXPECT_NE(errors.front().message().find(f->name()), std::string::npos);
    }
  }
  EXPECT_GT(refused, 150);  // most of the 27 fields × 8 values are out of range
}

TEST(SpecLimits, ThreadsAreBetweenOneAnd256) {
  for (int threads : {0, -1, 257, std::numeric_limits<std::int32_t>::max()}) {
    v1::JobSpec spec;
    spec.set_threads(threads);
    const auto errors = validate(spec);
    ASSERT_FALSE(errors.empty()) << threads;
    EXPECT_EQ(errors.front().field, "threads");
  }
  v1::JobSpec ok;
  ok.set_threads(2);
  EXPECT_TRUE(validate(ok).empty());
}

// The proto states each field's range as the limits have it, so that they cannot drift.
TEST(SpecLimits, TheProtoCommentsStateTheRanges) {
  std::ifstream in(SILOFLOW_PROTO_FILE);
  ASSERT_TRUE(in) << SILOFLOW_PROTO_FILE;
  std::stringstream text;
  text << in.rdbuf();
  const std::string proto = text.str();
  for (const auto* f : limited_fields()) {
    const std::string declaration = " " + f->name() + " = " + std::to_string(f->number()) + ";";
    const auto at = proto.find(declaration);
    ASSERT_NE(at, std::string::npos) << f->name();
    const auto comment_start = proto.rfind("//", at);
    const std::string comment = proto.substr(comment_start, at - comment_start);
    EXPECT_NE(comment.find("range " + protocol::range_text(protocol::parameter_limit(f->name()))),
              std::string::npos)
        << f->name() << ": " << comment;
  }
}

// A criterion added to the protocol, off by default, leaves the resolved spec (and so the job key
// of every run stored before it) as it was; given, it is part of the key and travels intact.
TEST(SpecLimits, TheSettlingSpeedIsInTheKeyOnlyWhenGiven) {
  protocol::DischargeSpec spec;
  const std::string before = canonical_parameters(resolved_parameters(spec));
  EXPECT_EQ(before.find("settle_max_bead_speed_cm_s"), std::string::npos) << before;
  spec.settle.max_bead_speed_cm_s = 0.01;
  const v1::JobSpec with_speed = resolved_parameters(spec);
  EXPECT_NE(canonical_parameters(with_speed).find("\"settle_max_bead_speed_cm_s\":0.01"),
            std::string::npos);
  EXPECT_NE(job_key(spec), job_key(protocol::DischargeSpec{}));
  EXPECT_EQ(to_discharge_spec(with_speed).settle.max_bead_speed_cm_s, 0.01);
}

}  // namespace
}  // namespace siloflow::wire
