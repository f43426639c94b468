#pragma once
// Echo any tt/ topic as JSON lines: the registry behind `ttctl echo`. One entry per name of tt::topics::kAll,
// each knowing its message type, so a tool can subscribe by topic name alone.

#include <chrono>
#include <cstddef>
#include <cstdio>
#include <functional>
#include <memory>
#include <span>
#include <string>
#include <string_view>

#include <nlohmann/json.hpp>

#include "tt/dds/endpoint.hpp"
#include "tt/dds/participant.hpp"

namespace tt::msgjson {

/// A reader of one topic that hands every sample to a callback as JSON (msgjson.hpp's mapping).
class TopicEcho {
 public:
  TopicEcho() = default;
  TopicEcho(const TopicEcho&) = delete;
  TopicEcho& operator=(const TopicEcho&) = delete;
  virtual ~TopicEcho() = default;

  /// The reader, for a WaitLoop (on_data) or a match check (wait_for_writers).
  [[nodiscard]] virtual tt::dds::ReaderBase& reader() noexcept = 0;
  /// Takes every available sample and calls `sink` with each, in arrival order; returns how many were taken.
  virtual std::size_t take_all(const std::function<void(const nlohmann::json&)>& sink) = 0;
};

/// Creates a TopicEcho on `participant` for topic `topic_name` (which may carry a shadow-mode prefix) with the
/// reader QoS of profile `qos_profile` (the unprefixed topic name). Throws tt::dds::DdsError.
using TopicEchoFactory = std::unique_ptr<TopicEcho> (*)(tt::dds::Participant& participant,
                                                        const std::string& topic_name,
                                                        const std::string& qos_profile);

/// The factory for `topic` (one of tt::topics::kAll, without prefix); nullptr for any other name.
[[nodiscard]] TopicEchoFactory topic_echo_factory(std::string_view topic) noexcept;

struct EchoOptions {
  std::string prefix{};                   ///< shadow-mode topic prefix (tt::topics::with_prefix); empty: none
  std::size_t count{0};                   ///< stop after this many samples; 0: no limit
  std::chrono::nanoseconds duration{0};   ///< stop after this long on the steady clock; 0: no limit
  /// Give up when no writer of the topic matched within this long (steady clock); 0: wait as long as the rest allows.
  std::chrono::milliseconds writer_timeout{0};
  std::FILE* out{stdout};                 ///< where the JSON lines go, one per sample, flushed after each
};

struct EchoResult {
  std::size_t printed{0};    ///< JSON lines written
  bool writer_found{false};  ///< a writer of the topic matched (false: gave up after options.writer_timeout)
};

/// Subscribes to one topic and prints its samples as JSON lines until options.count samples were printed,
/// options.duration passed, no writer matched within options.writer_timeout, or a shutdown (SIGINT/SIGTERM)
/// was requested. Throws tt::dds::DdsError when the reader cannot be created.
using EchoFunction = EchoResult (*)(tt::dds::Participant& participant, const EchoOptions& options);

/// The echo function of `topic` (one of tt::topics::kAll); nullptr for any other name.
[[nodiscard]] EchoFunction echo_topic(std::string_view topic) noexcept;

/// A sample of the topic's type from its serialized CDR (encapsulation header included), as JSON; throws
/// std::invalid_argument when the bytes do not decode as that type.
using CdrToJson = nlohmann::json (*)(std::span<const std::uint8_t> cdr);

/// The decoder of `topic` (one of tt::topics::kAll, without prefix); nullptr for any other name.
[[nodiscard]] CdrToJson cdr_to_json(std::string_view topic) noexcept;

}  // namespace tt::msgjson
