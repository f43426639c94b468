// `ttctl goal ...`, `ttctl cancel ID`, `ttctl status`: goals to tt-planner and their GoalStatus (DESIGN.md §1).
//
// The planner is there when our Goal writer matched its reader and our GoalStatus reader matched its writer.
// A goal is written only after that (tt/plan/goal is volatile: a goal written before the match would be
// lost); its answer is the GoalStatus with its goal_id, which is keyed and transient-local, so an answer
// that arrives before we look is still delivered.

#include <cstdio>
#include <optional>
#include <random>
#include <string>
#include <thread>

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include "dds_cli.hpp"
#include "tt/dds/clock.hpp"
#include "tt/dds/endpoint.hpp"
#include "tt/dds/wait_loop.hpp"
#include "tt/msgjson/msgjson.hpp"
#include "tt/msgs/GoalPubSubTypes.h"
#include "tt/msgs/GoalStatusPubSubTypes.h"
#include "tt/msgs/goal_refusal.hpp"
#include "tt/msgs/topics.hpp"

namespace tt::ttctl {
namespace {

using Clock = std::chrono::steady_clock;
using StatusReader = tt::dds::Reader<tt::GoalStatusPubSubType>;
using GoalWriter = tt::dds::Writer<tt::GoalPubSubType>;

constexpr const char* kGoalUsage = R"(usage: ttctl goal KIND [options]

Sends a goal to tt-planner and prints its GoalStatus as JSON lines on stdout.
kinds:
  circle [--centre X,Y] [--radii A,B] [--height Z] [--period T] [--periods N]
        the paper's eq. 31: x = cx + a cos wt + b sin wt, y = cy + b cos wt + a sin wt, w = 2 pi / T;
        defaults: centre 0,0, radii 0.2,0.1, height 0.4, period 1, periods 3
  line [--centre X,Y] [--radii A,B] [--height Z] [--period T] [--periods N]
        the paper's eq. 32: x = cx, y = cy + a cos wt; defaults: centre 0,0, radii 0.1,0, height 0.7,
        period 1, periods 3
  move-to X,Y,Z [--duration T]
        one minimum-jerk move of the centroid to (X,Y,Z); duration 0 (default): as fast as the limits allow
  waypoints X,Y,Z[:DURATION[:DWELL]] ...
        minimum-jerk segments through the points (pick and place); DURATION (default 0: the fastest feasible)
        to reach a point, DWELL (default 0) to stay there
  hold [--duration T]
        hold the current centroid for T s (default 0: until cancelled)
options of every kind:
  --id ID           goal id (default: goal-<time>-<random>)
  --payload KG      mass carried at the centroid during the goal (default 0)
  --wait            follow the goal until it ends (succeeded, aborted, cancelled, rejected); without it,
                    return after the planner's first answer (accepted, executing or rejected)
  --wait-ready S    while the planner refuses the goal because the loop is not ready yet (no rig state or
                    description, the rig not yet enabled, no IK service ready, the platform not yet at rest),
                    send it again, for up to S s; those refusals are logged, not printed; past S the last one
                    is the answer (exit 4)
Positions in the base frame [m], times [s]. --timeout bounds the wait for the planner's first answer; with
--wait the goal is then followed until it ends, or until the planner goes away.
exit status: 0 accepted/executing (no --wait) or succeeded; 3 no planner answered within --timeout, or the
planner went away; 4 rejected; 5 aborted; 6 cancelled; 2 bad usage; 1 DDS error; 130 interrupted
)";

constexpr const char* kCancelUsage = R"(usage: ttctl cancel ID [--wait]

Asks tt-planner to cancel the goal ID (a Goal of kind cancel). The goal brakes smoothly to rest and ends
cancelled. Without --wait, returns once the planner has received the request; with --wait, prints the goal's
GoalStatus as JSON lines until it ends.
exit status: 0 request received (no --wait) or goal cancelled; 3 no planner answered within --timeout;
4 the planner has no status for ID (with --wait); with --wait, the goal ended otherwise: 4 rejected,
5 aborted, 7 succeeded; 2 bad usage; 1 DDS error; 130 interrupted
)";

constexpr const char* kStatusUsage = R"(usage: ttctl status [--id ID] [--follow]

Prints the GoalStatus of every goal the planner knows (or of goal ID) as JSON lines: first the latest status
of each (transient-local history), then, with --follow, every new one until Ctrl-C. Without --follow it exits
once no more history arrives for 0.3 s.
exit status: 0 done; 3 no planner answered within --timeout; 4 --id names a goal the planner has no status
for; 2 bad usage; 1 DDS error
)";

// Without --follow, history is complete when the planner's writer has been matched and nothing new arrived
// for this long (transient-local history is sent right after the match; 0.3 s is ample on one host).
constexpr auto kHistoryQuiet = std::chrono::milliseconds{300};

bool is_terminal(tt::GoalState state) {
  return state == tt::GOAL_STATE_SUCCEEDED || state == tt::GOAL_STATE_ABORTED ||
         state == tt::GOAL_STATE_CANCELLED || state == tt::GOAL_STATE_REJECTED;
}

int exit_status_of(tt::GoalState state) {
  switch (state) {
    case tt::GOAL_STATE_REJECTED: return kExitRejected;
    case tt::GOAL_STATE_ABORTED: return kExitAborted;
    case tt::GOAL_STATE_CANCELLED: return kExitCancelled;
    default: return kExitOk;
  }
}

std::string default_goal_id() {
  // Unique enough across clients and restarts: wall-clock ms plus 32 random bits.
  std::random_device entropy;
  const auto ms = tt::dds::wall_now_ns() / 1'000'000;
  return fmt::format("goal-{:x}-{:08x}", ms, entropy());
}

int no_planner(const tt::dds::Participant& participant, const CommonOptions& common) {
  spdlog::error("no planner answered on domain {} within {:g} s (is tt-planner running?)", participant.domain_id(),
                common.timeout_s);
  return kExitNoAnswer;
}

int interrupted_while(const std::string& what) {
  spdlog::warn("interrupted while {}", what);
  return kExitInterrupted;
}

// Endpoints of a goal exchange; the status reader first, so no answer can slip past it.
struct GoalEndpoints {
  explicit GoalEndpoints(tt::dds::Participant& participant)
      : statuses{participant, std::string{tt::topics::kGoalStatus}},
        goals{participant, std::string{tt::topics::kGoal}} {}
  StatusReader statuses;
  GoalWriter goals;

  /// Both sides of the planner matched before `deadline`.
  bool planner_present(Clock::time_point deadline) {
    return goals.wait_for_readers(1, remaining(deadline)) && statuses.wait_for_writers(1, remaining(deadline));
  }
};

enum class FollowEnd { terminal, answered, timeout, planner_lost, interrupted };

struct FollowResult {
  FollowEnd end{FollowEnd::timeout};
  std::optional<tt::GoalStatus> last{};
};

// A refusal that says the loop is still coming up: --wait-ready sends the goal again.
bool refused_as_not_ready(const tt::GoalStatus& status) {
  return tt::msgs::refused_until_ready(status);
}

// Prints every status of `goal_id` as a JSON line: until the first one (bounded by first_deadline), then, when
// `until_terminal`, until the goal ends or the planner's writer is gone. A first answer for which `hold_back`
// is true ends the follow without being printed.
FollowResult follow(StatusReader& statuses, const std::string& goal_id, Clock::time_point first_deadline,
                    bool until_terminal, bool (*hold_back)(const tt::GoalStatus&) = nullptr) {
  FollowResult result;
  bool finished = false;
  tt::dds::WaitLoop loop;
  loop.on_data(statuses, [&] {
    statuses.take_all([&](const tt::GoalStatus& status, const eprosima::fastdds::dds::SampleInfo&) {
      if (finished || status.goal_id() != goal_id) return;
      if (!result.last && hold_back != nullptr && hold_back(status)) {
        result.last = status;
        finished = true;
        return;
      }
      print_json_line(tt::msgjson::to_json(status));
      result.last = status;
      if (!until_terminal || is_terminal(status.state())) finished = true;
    });
  });
  loop.run_until([&] { return finished || result.last.has_value(); }, remaining(first_deadline));
  if (!finished && result.last && until_terminal) {
    bool lost = false;
    loop.run_until(
        [&] {
          // The planner's participant lease (3 s in the local profile) bounds how long a dead planner goes unseen.
          lost = statuses.matched_writers() == 0;
          return finished || lost;
        },
        std::chrono::nanoseconds::max() / 2);
    if (!finished && lost) result.end = FollowEnd::planner_lost;
  }
  if (interrupted() && !finished) {
    result.end = FollowEnd::interrupted;
  } else if (finished) {
    result.end = is_terminal(result.last->state()) ? FollowEnd::terminal : FollowEnd::answered;
  } else if (result.end != FollowEnd::planner_lost) {
    result.end = FollowEnd::timeout;
  }
  return result;
}

void log_outcome(const tt::GoalStatus& status) {
  const auto state = tt::msgjson::to_name(status.state());
  if (status.state() == tt::GOAL_STATE_REJECTED || status.state() == tt::GOAL_STATE_ABORTED) {
    if (status.first_failing_time() >= 0.0) {
      spdlog::error("goal {} {}: {} (at t = {:g} s)", status.goal_id(), state, status.reason(),
                    status.first_failing_time());
    } else {
      spdlog::error("goal {} {}: {}", status.goal_id(), state, status.reason());
    }
  } else if (status.reason().empty()) {
    spdlog::info("goal {} {}", status.goal_id(), state);
  } else {
    spdlog::info("goal {} {}: {}", status.goal_id(), state, status.reason());
  }
}

// ------------------------------------------------------------------------------------------ goal building

void apply_periodic(tt::Goal& goal, const ParsedArgs& parsed, std::array<double, 2> radii, double height) {
  std::array<double, 2> centre{0.0, 0.0};
  double period = 1.0;
  std::uint32_t periods = 3;
  if (auto v = parsed.value("--centre")) {
    const auto xy = parse_list(*v, 2, "--centre");
    centre = {xy[0], xy[1]};
  }
  if (auto v = parsed.value("--radii")) {
    const auto ab = parse_list(*v, 2, "--radii");
    radii = {ab[0], ab[1]};
  }
  if (auto v = parsed.value("--height")) height = parse_number(*v, "--height");
  if (auto v = parsed.value("--period")) {
    period = parse_number(*v, "--period");
    if (period <= 0.0) throw UsageError("--period: must be > 0");
  }
  if (auto v = parsed.value("--periods")) periods = parse_count(*v, "--periods", 1);
  goal.centre_xy(centre);
  goal.radii(radii);
  goal.height(height);
  goal.period(period);
  goal.number_of_periods(periods);
}

std::array<double, 3> parse_point(std::string_view text, std::string_view what) {
  const auto xyz = parse_list(text, 3, what);
  return {xyz[0], xyz[1], xyz[2]};
}

tt::Waypoint parse_waypoint(const std::string& text) {
  // X,Y,Z[:DURATION[:DWELL]]
  tt::Waypoint waypoint;
  const std::string what = "waypoint '" + text + "'";
  const auto first = text.find(':');
  waypoint.position_base(parse_point(std::string_view{text}.substr(0, first), what));
  if (first != std::string::npos) {
    const auto second = text.find(':', first + 1);
    waypoint.segment_duration(parse_non_negative(
        std::string_view{text}.substr(first + 1, second == std::string::npos ? std::string::npos : second - first - 1),
        what + " duration"));
    if (second != std::string::npos) {
      waypoint.dwell(parse_non_negative(std::string_view{text}.substr(second + 1), what + " dwell"));
    }
  }
  return waypoint;
}

tt::Goal build_goal(const std::string& kind, const ParsedArgs& parsed) {
  tt::Goal goal;
  if (kind == "circle" || kind == "line") {
    if (!parsed.positional.empty()) throw UsageError(kind + " takes no positional argument");
    goal.kind(kind == "circle" ? tt::GOAL_KIND_CIRCLE_EQ31 : tt::GOAL_KIND_LINE_EQ32);
    // The paper's parameters (eq. 31, eq. 32).
    if (kind == "circle") {
      apply_periodic(goal, parsed, {0.2, 0.1}, 0.4);
    } else {
      apply_periodic(goal, parsed, {0.1, 0.0}, 0.7);
    }
  } else if (kind == "move-to") {
    if (parsed.positional.size() != 1) throw UsageError("move-to takes one target X,Y,Z");
    goal.kind(tt::GOAL_KIND_MOVE_TO);
    goal.target_base(parse_point(parsed.positional[0], "move-to target"));
    if (auto v = parsed.value("--duration")) goal.duration(parse_non_negative(*v, "--duration"));
  } else if (kind == "waypoints") {
    if (parsed.positional.empty()) throw UsageError("waypoints takes at least one X,Y,Z[:DURATION[:DWELL]]");
    goal.kind(tt::GOAL_KIND_WAYPOINTS);
    std::vector<tt::Waypoint> waypoints;
    for (const std::string& text : parsed.positional) waypoints.push_back(parse_waypoint(text));
    goal.waypoints(std::move(waypoints));
  } else if (kind == "hold") {
    if (!parsed.positional.empty()) throw UsageError("hold takes no positional argument");
    goal.kind(tt::GOAL_KIND_HOLD);
    if (auto v = parsed.value("--duration")) goal.duration(parse_non_negative(*v, "--duration"));
  } else {
    throw UsageError("unknown goal kind '" + kind + "' (circle, line, move-to, waypoints, hold)");
  }
  if (auto v = parsed.value("--payload")) goal.payload_mass(parse_non_negative(*v, "--payload"));
  goal.goal_id(parsed.value("--id").value_or(default_goal_id()));
  if (goal.goal_id().empty()) throw UsageError("--id: must not be empty");
  return goal;
}

}  // namespace

int run_goal(const Args& args) {
  if (args.empty() || wants_help(args)) {
    std::fputs(usage_with_common(kGoalUsage).c_str(), args.empty() ? stderr : stdout);
    return args.empty() ? kExitUsage : kExitOk;
  }
  const std::string kind = args[0];
  CommonOptions common;
  ParsedArgs parsed;
  const Args rest(args.begin() + 1, args.end());
  // Each kind accepts only its own options, so a misplaced one (--radii on move-to) is an error, not ignored.
  if (kind == "circle" || kind == "line") {
    parsed = parse_command_line(rest,
                                {{"--centre", true}, {"--radii", true}, {"--height", true}, {"--period", true},
                                 {"--periods", true}, {"--id", true}, {"--payload", true}, {"--wait", false},
                                 {"--wait-ready", true}},
                                common);
  } else if (kind == "move-to" || kind == "hold") {
    parsed = parse_command_line(
        rest, {{"--duration", true}, {"--id", true}, {"--payload", true}, {"--wait", false}, {"--wait-ready", true}},
        common);
  } else if (kind == "waypoints") {
    parsed = parse_command_line(rest, {{"--id", true}, {"--payload", true}, {"--wait", false}, {"--wait-ready", true}},
                                common);
  } else {
    throw UsageError("unknown goal kind '" + kind + "' (circle, line, move-to, waypoints, hold)");
  }
  tt::Goal goal = build_goal(kind, parsed);
  const bool wait = parsed.has("--wait");
  const std::optional<std::string> wait_ready = parsed.value("--wait-ready");
  const double wait_ready_s = wait_ready ? parse_non_negative(*wait_ready, "--wait-ready") : 0.0;

  const auto deadline = Clock::now() + common.timeout;
  tt::dds::Participant participant = open_participant(common.dds);
  GoalEndpoints endpoints{participant};
  if (!endpoints.planner_present(deadline)) {
    if (interrupted()) return interrupted_while("waiting for the planner");
    return no_planner(participant, common);
  }
  const auto ready_deadline = Clock::now() + std::chrono::duration_cast<Clock::duration>(
                                                 std::chrono::duration<double>(wait_ready_s));
  FollowResult result;
  std::string last_refusal;
  for (;;) {
    goal.header().stamp_ns(tt::dds::wall_now_ns());
    if (!endpoints.goals.write(goal)) throw std::runtime_error("the goal could not be written (see the log above)");
    spdlog::info("goal {} ({}) sent on domain {}", goal.goal_id(), tt::msgjson::to_name(goal.kind()),
                 participant.domain_id());
    const bool may_retry = wait_ready_s > 0.0 && Clock::now() < ready_deadline;
    // Each attempt has the whole --timeout for its answer once retries are asked for.
    result = follow(endpoints.statuses, goal.goal_id(), wait_ready_s > 0.0 ? Clock::now() + common.timeout : deadline,
                    wait, may_retry ? &refused_as_not_ready : nullptr);
    if (!may_retry || !result.last || !refused_as_not_ready(*result.last)) break;
    if (result.last->reason() != last_refusal) spdlog::info("not ready yet: {}", result.last->reason());
    last_refusal = result.last->reason();
    if (interrupted()) return interrupted_while("waiting for the loop to be ready");
    std::this_thread::sleep_for(std::chrono::milliseconds(200));
  }
  switch (result.end) {
    case FollowEnd::timeout: return no_planner(participant, common);
    case FollowEnd::interrupted:
      spdlog::warn("interrupted; goal {} goes on (ttctl cancel {} stops it)", goal.goal_id(), goal.goal_id());
      return kExitInterrupted;
    case FollowEnd::planner_lost:
      spdlog::error("the planner went away on domain {} while goal {} was {}", participant.domain_id(),
                    goal.goal_id(), tt::msgjson::to_name(result.last->state()));
      return kExitNoAnswer;
    case FollowEnd::terminal:
    case FollowEnd::answered: break;
  }
  log_outcome(*result.last);
  return exit_status_of(result.last->state());
}

int run_cancel(const Args& args) {
  if (wants_help(args)) {
    std::fputs(usage_with_common(kCancelUsage).c_str(), stdout);
    return kExitOk;
  }
  CommonOptions common;
  const ParsedArgs parsed = parse_command_line(args, {{"--wait", false}}, common);
  if (parsed.positional.size() != 1 || parsed.positional[0].empty()) throw UsageError("cancel takes one goal ID");
  const bool wait = parsed.has("--wait");
  tt::Goal cancel;
  cancel.kind(tt::GOAL_KIND_CANCEL);
  cancel.goal_id(parsed.positional[0]);

  const auto deadline = Clock::now() + common.timeout;
  tt::dds::Participant participant = open_participant(common.dds);
  GoalEndpoints endpoints{participant};
  if (!endpoints.planner_present(deadline)) {
    if (interrupted()) return interrupted_while("waiting for the planner");
    return no_planner(participant, common);
  }
  cancel.header().stamp_ns(tt::dds::wall_now_ns());
  if (!endpoints.goals.write(cancel)) throw std::runtime_error("the cancel could not be written (see the log above)");
  if (!wait) {
    // Acknowledged by every matched reader, the planner's included (this waits for the writer's next
    // heartbeat, up to its period). With --wait the goal's status is the answer instead.
    if (!endpoints.goals.wait_for_acknowledgments(remaining(deadline))) {
      if (interrupted()) return interrupted_while("waiting for the planner");
      return no_planner(participant, common);
    }
    spdlog::info("cancel of goal {} received by the planner", cancel.goal_id());
    return kExitOk;
  }

  // A status of the goal (transient-local: it arrives even if the goal ended long ago) within the timeout,
  // then its end. The planner answers nothing for a goal that is not running, so a goal it never had ends here.
  const FollowResult result = follow(endpoints.statuses, cancel.goal_id(), deadline, true);
  switch (result.end) {
    case FollowEnd::timeout:
      spdlog::error("the planner has no status for goal {}", cancel.goal_id());
      return kExitRejected;
    case FollowEnd::interrupted: return interrupted_while("waiting for goal " + cancel.goal_id() + " to end");
    case FollowEnd::planner_lost:
      spdlog::error("the planner went away on domain {} before goal {} ended", participant.domain_id(),
                    cancel.goal_id());
      return kExitNoAnswer;
    case FollowEnd::terminal:
    case FollowEnd::answered: break;
  }
  log_outcome(*result.last);
  switch (result.last->state()) {
    case tt::GOAL_STATE_CANCELLED: return kExitOk;
    case tt::GOAL_STATE_SUCCEEDED: return kExitSucceeded;
    default: return exit_status_of(result.last->state());
  }
}

int run_status(const Args& args) {
  if (wants_help(args)) {
    std::fputs(usage_with_common(kStatusUsage).c_str(), stdout);
    return kExitOk;
  }
  CommonOptions common;
  const ParsedArgs parsed = parse_command_line(args, {{"--id", true}, {"--follow", false}}, common);
  if (!parsed.positional.empty()) throw UsageError("status takes no positional argument (use --id ID)");
  const std::optional<std::string> id = parsed.value("--id");
  const bool follow_new = parsed.has("--follow");

  const auto deadline = Clock::now() + common.timeout;
  tt::dds::Participant participant = open_participant(common.dds);
  StatusReader statuses{participant, std::string{tt::topics::kGoalStatus}};
  if (!statuses.wait_for_writers(1, remaining(deadline))) {
    if (interrupted()) return interrupted_while("waiting for the planner");
    return no_planner(participant, common);
  }
  std::size_t printed = 0;
  auto last_sample = Clock::now();
  tt::dds::WaitLoop loop;
  loop.on_data(statuses, [&] {
    statuses.take_all([&](const tt::GoalStatus& status, const eprosima::fastdds::dds::SampleInfo&) {
      last_sample = Clock::now();
      if (id && status.goal_id() != *id) return;
      print_json_line(tt::msgjson::to_json(status));
      ++printed;
    });
  });
  // The idle wake-up of a WaitLoop is 0.5 s; tick faster so the quiet period is measured to 50 ms.
  loop.every(std::chrono::milliseconds{50}, [] {});
  if (follow_new) {
    loop.run();
    return kExitOk;
  }
  loop.run_until([&] { return Clock::now() - last_sample >= kHistoryQuiet; }, common.timeout + kHistoryQuiet);
  if (interrupted()) return kExitInterrupted;
  if (id && printed == 0) {
    spdlog::error("the planner has no status for goal {}", *id);
    return kExitRejected;
  }
  return kExitOk;
}

}  // namespace tt::ttctl
