// A run's report as a person reads it: what `siloflow run` prints at the end and `siloflow show`
// prints for a stored run, the same text from the same message.
#pragma once

#include <string>

#include "siloflow/v1/siloflow.pb.h"

namespace siloflow::cli {

std::string run_report_text(const v1::RunReport& report);

}  // namespace siloflow::cli
