// `ttctl rig enable|disable|estop|reset|state`: lifecycle requests to the rig (tt-twin or tt-bridge) and its
// state. A request is written once the rig's RigControl reader matched; success is a RigState in the mode
// the request leads to (enable -> enabled, disable -> disabled, estop -> estop, reset -> disabled).

#include <cstdio>
#include <optional>
#include <string>

#include <spdlog/spdlog.h>

#include "dds_cli.hpp"
#include "tt/dds/clock.hpp"
#include "tt/dds/endpoint.hpp"
#include "tt/dds/wait_loop.hpp"
#include "tt/msgjson/msgjson.hpp"
#include "tt/msgs/RigControlPubSubTypes.h"
#include "tt/msgs/RigDescriptionPubSubTypes.h"
#include "tt/msgs/RigStatePubSubTypes.h"
#include "tt/msgs/topics.hpp"

namespace tt::ttctl {
namespace {

using Clock = std::chrono::steady_clock;

constexpr const char* kRigUsage = R"(usage: ttctl rig enable|disable|estop|reset [--reason TEXT]
       ttctl rig state

enable, disable, estop, reset: writes a RigControl request and waits until a RigState shows the mode it leads
to (enable -> enabled, disable -> disabled, estop -> estop, reset -> disabled: the rig never moves by itself
after a reset); prints that RigState as a JSON line.
state: prints {"state": <one RigState>, "description": <the RigDescription, or null>} as one JSON line.
options:
  --reason TEXT   who asks and why, for the rig's log (default "ttctl")
exit status: 0 done; 3 no rig answered within --timeout; 4 the rig did not reach the mode within --timeout
(e.g. enable while faulted: reset first); 2 bad usage; 1 DDS error; 130 interrupted
)";

struct Request {
  std::string_view name;
  tt::RigRequest request;
  tt::RigMode expected;
};
constexpr Request kRequests[] = {
    {"enable", tt::RIG_REQUEST_ENABLE, tt::RIG_MODE_ENABLED},
    {"disable", tt::RIG_REQUEST_DISABLE, tt::RIG_MODE_DISABLED},
    {"estop", tt::RIG_REQUEST_ESTOP, tt::RIG_MODE_ESTOP},
    {"reset", tt::RIG_REQUEST_RESET, tt::RIG_MODE_DISABLED},
};

int no_rig(const tt::dds::Participant& participant, const CommonOptions& common) {
  spdlog::error("no rig answered on domain {} within {:g} s (is tt-twin or tt-bridge running?)",
                participant.domain_id(), common.timeout_s);
  return kExitNoAnswer;
}

int rig_state(const CommonOptions& common) {
  const auto deadline = Clock::now() + common.timeout;
  tt::dds::Participant participant = open_participant(common.dds);
  tt::dds::Reader<tt::RigStatePubSubType> states{participant, std::string{tt::topics::kRigState}};
  tt::dds::Reader<tt::RigDescriptionPubSubType> descriptions{participant, std::string{tt::topics::kRigDescription}};
  std::optional<tt::RigState> state;
  std::optional<tt::RigDescription> description;
  tt::dds::WaitLoop loop;
  loop.on_data(states, [&] {
    states.take_all([&](const tt::RigState& s, const eprosima::fastdds::dds::SampleInfo&) { state = s; });
  });
  loop.on_data(descriptions, [&] {
    descriptions.take_all(
        [&](const tt::RigDescription& d, const eprosima::fastdds::dds::SampleInfo&) { description = d; });
  });
  loop.run_until([&] { return state && description; }, remaining(deadline));
  if (interrupted()) return kExitInterrupted;
  if (!state) return no_rig(participant, common);
  if (!description) spdlog::warn("the rig published no RigDescription within {:g} s", common.timeout_s);
  print_json_line({{"state", tt::msgjson::to_json(*state)},
                   {"description", description ? tt::msgjson::to_json(*description) : nlohmann::json(nullptr)}});
  return kExitOk;
}

int rig_request(const Request& request, const std::string& reason, const CommonOptions& common) {
  const auto deadline = Clock::now() + common.timeout;
  tt::dds::Participant participant = open_participant(common.dds);
  tt::dds::Reader<tt::RigStatePubSubType> states{participant, std::string{tt::topics::kRigState}};
  tt::dds::Writer<tt::RigControlPubSubType> controls{participant, std::string{tt::topics::kRigControl}};
  // The rig is there when it reads requests and writes states; tt/rig/control is volatile, so a request
  // written before the match would be lost.
  if (!controls.wait_for_readers(1, remaining(deadline)) || !states.wait_for_writers(1, remaining(deadline))) {
    if (interrupted()) return kExitInterrupted;
    return no_rig(participant, common);
  }
  tt::RigControl control;
  control.header().stamp_ns(tt::dds::wall_now_ns());
  control.request(request.request);
  control.reason(reason);
  if (!controls.write(control)) throw std::runtime_error("the request could not be written (see the log above)");
  spdlog::info("rig {} requested on domain {}", request.name, participant.domain_id());

  std::optional<tt::RigState> last;
  bool reached = false;
  tt::dds::WaitLoop loop;
  loop.on_data(states, [&] {
    states.take_all([&](const tt::RigState& s, const eprosima::fastdds::dds::SampleInfo&) {
      if (reached) return;
      last = s;
      reached = s.mode() == request.expected;
    });
  });
  loop.run_until([&] { return reached; }, remaining(deadline));
  if (reached) {
    print_json_line(tt::msgjson::to_json(*last));
    spdlog::info("rig {}", tt::msgjson::to_name(last->mode()));
    return kExitOk;
  }
  if (interrupted()) return kExitInterrupted;
  if (!last) return no_rig(participant, common);
  spdlog::error("the rig did not become {} within {:g} s: it reports {}{}{}", tt::msgjson::to_name(request.expected),
                common.timeout_s, tt::msgjson::to_name(last->mode()), last->fault_text().empty() ? "" : ": ",
                last->fault_text());
  return kExitRejected;
}

}  // namespace

int run_rig(const Args& args) {
  if (args.empty() || wants_help(args)) {
    std::fputs(usage_with_common(kRigUsage).c_str(), args.empty() ? stderr : stdout);
    return args.empty() ? kExitUsage : kExitOk;
  }
  const std::string action = args[0];
  CommonOptions common;
  if (action == "state") {
    const ParsedArgs parsed = parse_command_line(Args(args.begin() + 1, args.end()), {}, common);
    if (!parsed.positional.empty()) throw UsageError("rig state takes no positional argument");
    return rig_state(common);
  }
  for (const Request& request : kRequests) {
    if (request.name != action) continue;
    const ParsedArgs parsed = parse_command_line(Args(args.begin() + 1, args.end()), {{"--reason", true}}, common);
    if (!parsed.positional.empty()) throw UsageError("rig " + action + " takes no positional argument");
    return rig_request(request, parsed.value("--reason").value_or("ttctl"), common);
  }
  throw UsageError("unknown rig action '" + action + "' (enable, disable, estop, reset, state)");
}

}  // namespace tt::ttctl
