#include "pgm/run_monitor.hpp"

#include <chrono>
#include <string>

#include "pgm/enum_names.hpp"
#include "pgm/errors.hpp"

namespace pgm {

namespace {

constexpr EnumName<StopReason> kStopReasonNames[] = {
    {StopReason::kNone, "none"},
    {StopReason::kConverged, "converged"},
    {StopReason::kIterationLimit, "iteration-limit"},
    {StopReason::kTimeLimit, "time-limit"},
    {StopReason::kCallback, "callback"},
    {StopReason::kCompleted, "completed"},
    {StopReason::kStalled, "stalled"},
    {StopReason::kFailed, "failed"},
    {StopReason::kSinglePass, "single-pass"},
    {StopReason::kExact, "exact"},
};

}  // namespace

std::string to_string(StopReason r) { return std::string(name_of(kStopReasonNames, r)); }

StopReason parse_stop_reason(std::string_view name) {
  return parse_name<OptionsError>(kStopReasonNames, name, "stop reason");
}

std::vector<std::string_view> stop_reason_names() { return names_of(kStopReasonNames); }

double steady_clock_seconds() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

void validate_max_seconds(double max_seconds, const char* prefix) {
  if (!(max_seconds >= 0.0)) {
    throw OptionsError(std::string(prefix) + "max_seconds must be >= 0 (0 or inf: no limit), got " +
                       std::to_string(max_seconds));
  }
}

}  // namespace pgm
