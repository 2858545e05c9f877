#include "wire/job_key.h"

#include <google/protobuf/util/json_util.h>

#include <cstdio>
#include <cstdlib>
#include <nlohmann/json.hpp>

#include "wire/run_report.h"

#ifndef SILOFLOW_ENGINE_VERSION
#define SILOFLOW_ENGINE_VERSION "unknown"
#endif

namespace siloflow::wire {
namespace {

nlohmann::json canonical(const nlohmann::json& v) {
  if (v.is_object()) {
    nlohmann::json out = nlohmann::json::object();  // std::map: sorted keys
    for (auto it = v.begin(); it != v.end(); ++it) out[it.key()] = canonical(it.value());
    return out;
  }
  if (v.is_number_float()) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.12g", v.get<double>());
    return std::strtod(buf, nullptr);
  }
  return v;
}

}  // namespace

std::string fingerprint(const std::string& text) {
  std::uint64_t h = 0xcbf29ce484222325ULL;
  for (unsigned char c : text) {
    h ^= c;
    h *= 0x100000001b3ULL;
  }
  char buf[17];
  std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(h));
  return buf;
}

std::string canonical_parameters(const v1::JobSpec& resolved) {
  v1::JobSpec spec = resolved;
  spec.clear_threads();
  std::string json;
  google::protobuf::util::JsonPrintOptions options;
  options.preserve_proto_field_names = true;
  (void)google::protobuf::util::MessageToJsonString(spec, &json, options);
  return canonical(nlohmann::json::parse(json)).dump();
}

std::string job_key(const std::string& engine_version, const v1::JobSpec& resolved) {
  return fingerprint(engine_version + "|" + canonical_parameters(resolved));
}

std::string job_key(const protocol::DischargeSpec& spec) {
  return job_key(SILOFLOW_ENGINE_VERSION, resolved_parameters(spec));
}

}  // namespace siloflow::wire
