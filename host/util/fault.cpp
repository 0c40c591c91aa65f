#include "util/fault.h"

#include <charconv>
#include <chrono>
#include <cstdlib>
#include <stdexcept>
#include <string_view>
#include <thread>

namespace pray {
namespace {

// A whole non-negative decimal number, or '*' (-1).
std::optional<int> parse_target(std::string_view text) {
  if (text == "*") return -1;
  int value = 0;
  const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), value);
  if (text.empty() || ec != std::errc() || end != text.data() + text.size() || value < 0)
    return std::nullopt;
  return value;
}

}  // namespace

std::optional<InjectedFault> parse_fault(const std::string& spec) {
  const auto at = spec.find('@');
  if (at == std::string::npos) return std::nullopt;
  InjectedFault f;
  f.spec = spec;
  f.kind = spec.substr(0, at);
  if (f.kind != "throw" && f.kind != "exit" && f.kind != "hang" && f.kind != "cl" &&
      f.kind != "slow" && f.kind != "resend" && f.kind != "late")
    return std::nullopt;
  const std::string_view where = std::string_view(spec).substr(at + 1);
  const auto colon = where.find(':');
  const auto target = parse_target(where.substr(0, colon));
  if (!target) return std::nullopt;
  f.target = *target;
  if (colon != std::string_view::npos) {
    const auto frame = parse_target(where.substr(colon + 1));
    if (!frame) return std::nullopt;
    f.frame = *frame;
  }
  return f;
}

const std::optional<InjectedFault>& injected_fault() {
  static const std::optional<InjectedFault> fault = [] {
    const char* spec = std::getenv("PRAY_FAULT");
    return spec ? parse_fault(spec) : std::nullopt;
  }();
  return fault;
}

bool fault_injected(const std::string& kind, int target, int frame) {
  const auto& f = injected_fault();
  return f && f->hits(kind, target, frame);
}

void inject_rank_fault(int rank, int frame) {
  const auto& fault = injected_fault();
  if (!fault) return;
  if (fault_injected("throw", rank, frame))
    throw std::runtime_error("injected fault (PRAY_FAULT=" + fault->spec + ")");
  if (fault_injected("exit", rank, frame)) std::_Exit(3);
  if (fault_injected("hang", rank, frame))
    for (;;) std::this_thread::sleep_for(std::chrono::seconds(1));
}

void inject_rank_delay(int rank, int frame) {
  if (fault_injected("late", rank, frame)) std::this_thread::sleep_for(kInjectedDelay);
}

}  // namespace pray
