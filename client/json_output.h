// The CLI's JSON: whole messages by protobuf's JSON mapping (the proto's field names), and a run's
// row by the store's columns (storage/run_columns.h), numbers as numbers and an absent value as
// null, so `siloflow runs --json`, `export` and the Python rows name every column alike.
#pragma once

#include <google/protobuf/message.h>

#include <nlohmann/json.hpp>
#include <string>

#include "siloflow/v1/siloflow.pb.h"

namespace siloflow::cli {

nlohmann::ordered_json message_json(const google::protobuf::Message& message);
nlohmann::ordered_json row_json(const v1::RunSummary& row);

}  // namespace siloflow::cli
