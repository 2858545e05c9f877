#include "client/json_output.h"

#include <google/protobuf/util/json_util.h>

#include "storage/run_columns.h"

namespace siloflow::cli {

namespace {

using google::protobuf::FieldDescriptor;

bool is_64_bit(const FieldDescriptor* f) {
  return f->cpp_type() == FieldDescriptor::CPPTYPE_INT64 ||
         f->cpp_type() == FieldDescriptor::CPPTYPE_UINT64;
}

// protobuf's JSON mapping writes 64-bit integers as strings (for JavaScript's doubles); the CLI
// writes them as numbers, as its rows do, so that a run_id reads the same everywhere.
void int64_as_numbers(const google::protobuf::Message& m, nlohmann::ordered_json& j) {
  const auto* d = m.GetDescriptor();
  const auto* r = m.GetReflection();
  for (int i = 0; i < d->field_count(); ++i) {
    const auto* f = d->field(i);
    if (!j.contains(f->name())) continue;
    auto& v = j[f->name()];
    if (f->is_repeated()) {
      for (int k = 0; k < r->FieldSize(m, f); ++k) {
        if (is_64_bit(f)) {
          v[k] = f->cpp_type() == FieldDescriptor::CPPTYPE_INT64
                     ? nlohmann::ordered_json(r->GetRepeatedInt64(m, f, k))
                     : nlohmann::ordered_json(r->GetRepeatedUInt64(m, f, k));
        } else if (f->cpp_type() == FieldDescriptor::CPPTYPE_MESSAGE) {
          int64_as_numbers(r->GetRepeatedMessage(m, f, k), v[k]);
        }
      }
    } else if (is_64_bit(f)) {
      v = f->cpp_type() == FieldDescriptor::CPPTYPE_INT64
              ? nlohmann::ordered_json(r->GetInt64(m, f))
              : nlohmann::ordered_json(r->GetUInt64(m, f));
    } else if (f->cpp_type() == FieldDescriptor::CPPTYPE_MESSAGE) {
      int64_as_numbers(r->GetMessage(m, f), v);
    }
  }
}

}  // namespace

nlohmann::ordered_json message_json(const google::protobuf::Message& m) {
  std::string out;
  google::protobuf::util::JsonPrintOptions options;
  options.preserve_proto_field_names = true;
  options.always_print_primitive_fields = true;
  (void)google::protobuf::util::MessageToJsonString(m, &out, options);
  auto j = nlohmann::ordered_json::parse(out);
  int64_as_numbers(m, j);
  return j;
}

nlohmann::ordered_json row_json(const v1::RunSummary& row) {
  using google::protobuf::FieldDescriptor;
  nlohmann::ordered_json out = nlohmann::ordered_json::object();
  const auto* r = row.GetReflection();
  for (const auto* c : storage::run_columns()) {
    auto& v = out[c->name()];
    if (!storage::column_set(row, c)) continue;  // stays null
    switch (c->cpp_type()) {
      case FieldDescriptor::CPPTYPE_DOUBLE:
        v = r->GetDouble(row, c);
        break;
      case FieldDescriptor::CPPTYPE_STRING:
        v = r->GetString(row, c);
        break;
      case FieldDescriptor::CPPTYPE_INT64:
        v = r->GetInt64(row, c);
        break;
      case FieldDescriptor::CPPTYPE_UINT64:
        v = r->GetUInt64(row, c);
        break;
      case FieldDescriptor::CPPTYPE_INT32:
        v = r->GetInt32(row, c);
        break;
      case FieldDescriptor::CPPTYPE_BOOL:
        v = r->GetBool(row, c);
        break;
      default:
        break;
    }
  }
  return out;
}

}  // namespace siloflow::cli
