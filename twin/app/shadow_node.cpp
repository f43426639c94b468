#include "shadow_node.hpp"

#include <stdexcept>

#include "tt/convert/dynamics_model.hpp"
#include "tt/convert/pose_estimate.hpp"
#include "tt/convert/rig_description.hpp"
#include "tt/convert/vector.hpp"
#include "tt/msgs/ActuatorCommandPubSubTypes.h"
#include "tt/msgs/RigDescriptionPubSubTypes.h"
#include "tt/msgs/RigStatePubSubTypes.h"
#include "tt/msgs/TwinTruthPubSubTypes.h"
#include "tt/msgs/topics.hpp"
#include "tt/twin_rig/shadow_twin.hpp"

namespace tt::twin_app {
namespace {

class ShadowNode {
 public:
  ShadowNode(dds::Node& node, const ShadowOptions& o)
      : node_(node),
        options_(o),
        description_(node.participant(), topics::with_prefix(o.prefix, topics::kRigDescription), std::string(topics::kRigDescription)),
        predictions_(node.participant(), topics::with_prefix(o.prefix, topics::kRigState), std::string(topics::kRigState)),
        truth_(node.participant(), topics::with_prefix(o.prefix, topics::kTwinTruth), std::string(topics::kTwinTruth)),
        commands_(node.participant(), std::string(topics::kActuatorCommand), std::string(topics::kActuatorCommand)),
        states_(node.participant(), std::string(topics::kRigState), std::string(topics::kRigState)),
        shadow_({.model = o.model,
                 .commands = o.wall_time ? twin_rig::CommandInterpretation::follower : twin_rig::CommandInterpretation::lockstep,
                 .resync_period = o.resync_period,
                 .command_timeout = o.command_timeout}) {
    tt::RigDescription d = convert::describe_rig(o.model, convert::Backend::twin, TT_VERSION, o.command_timeout);
    description_.write(d);
    node_.loop().on_data(commands_, [this] { on_commands(); });
    node_.loop().on_data(states_, [this] { on_states(); });
    node_.log().info("shadow of the rig on tt/: {} model, predictions on {}; reset to the measured state at start, at "
                     "each enable{}", tt::to_string(o.model.actuator.kind), topics::with_prefix(o.prefix, topics::kRigState),
                     o.resync_period > 0 ? " and every " + std::to_string(o.resync_period) + " s" : "");
  }

 private:
  void on_commands() {
    commands_.take_all([this](const tt::ActuatorCommand& c, const auto&) {
      shadow_.on_command({.seq = c.header().seq(),
                          .stamp_ns = c.header().stamp_ns(),
                          .length = convert::to_eigen(c.length_commanded()),
                          .rate = convert::to_eigen(c.length_rate_commanded())});
    });
  }

  void on_states() {
    states_.take_all([this](const tt::RigState& s, const auto&) {
      const std::uint64_t restarts = shadow_.restarts();
      const std::optional<twin_rig::Prediction> p =
          shadow_.on_measurement({.stamp_ns = s.header().stamp_ns(),
                                  .measured = {0.0, convert::to_eigen(s.length_measured()),
                                               convert::to_eigen(s.length_rate_measured()),
                                               convert::to_eigen(s.force_measured())},
                                  .pressure_a = convert::to_eigen(s.pressure_a()),
                                  .pressure_b = convert::to_eigen(s.pressure_b()),
                                  .estimate = convert::read_pose_estimate(s),
                                  .enabled = s.mode() == tt::RIG_MODE_ENABLED,
                                  .last_command_seq = s.last_command_seq()});
      if (shadow_.restarts() != restarts) {
        node_.report_error("shadow restarted from the measurement: " + shadow_.failure());
      } else if (!started_ && shadow_.started()) {
        started_ = true;
        node_.log().info("started from the rig's state at stamp {} ns", s.header().stamp_ns());
      }
      if (p) publish(*p, s);
    });
  }

  void publish(const twin_rig::Prediction& p, const tt::RigState& measured) {
    tt::RigState st;
    st.header().stamp_ns(p.stamp_ns);
    st.length_measured(convert::to_array(p.predicted.length));
    st.length_rate_measured(convert::to_array(p.predicted.length_rate));
    st.force_measured(convert::to_array(p.predicted.force));
    st.pressure_a(convert::to_array(p.plant.pressure_a));
    st.pressure_b(convert::to_array(p.plant.pressure_b));
    estimation::Estimate e;
    e.kind = estimation::EstimateKind::dynamic;
    e.r_world = p.plant.r_world;
    e.q_world_platform = p.plant.q_world_platform;
    e.v_world = p.plant.v_world;
    e.omega_body = p.plant.omega_body;
    convert::write_pose_estimate(e, st);
    // The shadow mirrors the rig's mode; its own faults go to Health, not into the rig's flags.
    st.mode(measured.mode());
    st.last_command_seq(p.last_command_seq);
    predictions_.write(st);
    tt::TwinTruth truth = convert::twin_truth_from(options_.model, p.plant, p.stamp_ns);
    truth_.write(truth);
  }

  dds::Node& node_;
  ShadowOptions options_;
  dds::Writer<tt::RigDescriptionPubSubType> description_;
  dds::Writer<tt::RigStatePubSubType> predictions_;
  dds::Writer<tt::TwinTruthPubSubType> truth_;
  dds::Reader<tt::ActuatorCommandPubSubType> commands_;
  dds::Reader<tt::RigStatePubSubType> states_;
  twin_rig::ShadowTwin shadow_;
  bool started_{false};
};

}  // namespace

void run_shadow_node(dds::Node& node, const ShadowOptions& options) {
  if (options.prefix.empty())
    throw std::invalid_argument("--shadow needs --topic-prefix P: the shadow must not publish on the rig's own topics");
  ShadowNode shadow(node, options);
  node.run();
}

}  // namespace tt::twin_app
