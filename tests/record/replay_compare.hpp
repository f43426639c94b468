#pragma once
// The replay regression tests' comparison: samples decoded from a recording against samples a process under
// test published, field by field with a tolerance, and a diff a person can read when they differ.
#include <cmath>
#include <cstdint>
#include <iomanip>
#include <sstream>
#include <string>
#include <string_view>
#include <vector>

#include <fastdds/rtps/common/SerializedPayload.h>

#include "sample_values.hpp"
#include "tt/mcap/mcap.hpp"

namespace tt::test {

/// |recorded - replayed| <= absolute + relative * max(|recorded|, |replayed|) for floating-point fields;
/// integers, enums, booleans and strings must be equal.
struct Tolerance {
  double absolute{0.0};
  double relative{0.0};
  /// Fields not compared, by their path (".header.seq"): what depends on the run rather than on the inputs.
  std::vector<std::string> ignored{".header.seq", ".header.writer_id"};
};

/// One sample pair that differs: where it is in the stream, and every field that differs.
struct SampleDiff {
  std::string where;
  std::vector<std::string> fields;
};

/// The outcome of comparing one topic's samples.
struct TopicDiff {
  std::string topic;
  std::size_t compared{0};
  std::vector<SampleDiff> samples{};  ///< those that differ
  std::vector<std::string> missing{};  ///< recorded samples the run did not reproduce at all
  [[nodiscard]] bool equal() const { return samples.empty() && missing.empty(); }
  /// A readable summary: counts, then the first `max_samples` differing samples with their fields.
  [[nodiscard]] std::string report(std::size_t max_samples = 5, std::size_t max_fields = 6) const {
    std::ostringstream out;
    out << topic << ": " << compared << " compared, " << samples.size() << " differ, " << missing.size()
        << " missing";
    for (std::size_t i = 0; i < std::min(missing.size(), max_samples); ++i) out << "\n  missing: " << missing[i];
    for (std::size_t i = 0; i < std::min(samples.size(), max_samples); ++i) {
      out << "\n  " << samples[i].where << ":";
      const auto& f = samples[i].fields;
      for (std::size_t j = 0; j < std::min(f.size(), max_fields); ++j) out << "\n    " << f[j];
      if (f.size() > max_fields) out << "\n    ... and " << f.size() - max_fields << " more fields";
    }
    if (samples.size() > max_samples) out << "\n  ... and " << samples.size() - max_samples << " more samples";
    return out.str();
  }
};

inline std::string format_double(double v) {
  std::ostringstream s;
  s << std::setprecision(12) << v;
  return s.str();
}

template <class T>
void collect_tolerant_differences(const T& recorded, const T& replayed, const std::string& name,
                                  const Tolerance& tolerance, std::vector<std::string>& out) {
  for (const std::string& ignored : tolerance.ignored)
    if (name == ignored) return;
  if constexpr (is_struct<T>::value) {
    for_each_field(static_cast<const T*>(nullptr), [&](const char* member, auto accessor) {
      collect_tolerant_differences(accessor(recorded), accessor(replayed), name + "." + member, tolerance, out);
    });
  } else if constexpr (is_std_array<T>::value || is_std_vector<T>::value) {
    if (recorded.size() != replayed.size()) {
      out.push_back(name + ": recorded " + std::to_string(recorded.size()) + " elements, replayed " +
                    std::to_string(replayed.size()));
      return;
    }
    for (std::size_t i = 0; i < recorded.size(); ++i)
      collect_tolerant_differences(recorded[i], replayed[i], name + "[" + std::to_string(i) + "]", tolerance, out);
  } else if constexpr (std::is_floating_point_v<T>) {
    const double a = recorded;
    const double b = replayed;
    if (std::isnan(a) && std::isnan(b)) return;
    const double bound = tolerance.absolute + tolerance.relative * std::max(std::abs(a), std::abs(b));
    if (!(std::abs(a - b) <= bound)) {
      out.push_back(name + ": recorded " + format_double(a) + ", replayed " + format_double(b) + " (off by " +
                    format_double(b - a) + ", tolerance " + format_double(bound) + ")");
    }
  } else {
    std::vector<std::string> exact;
    collect_differences(recorded, replayed, name, exact);
    for (auto& e : exact) out.push_back(e + " (recorded != replayed)");
  }
}

/// Every field of `replayed` that differs from `recorded` beyond the tolerance.
template <class T>
[[nodiscard]] std::vector<std::string> tolerant_differences(const T& recorded, const T& replayed,
                                                            const Tolerance& tolerance) {
  std::vector<std::string> out;
  collect_tolerant_differences(recorded, replayed, "", tolerance, out);
  return out;
}

/// The samples of `topic` in a recording, decoded with this build's type, in file (log time) order.
template <class PubSub>
[[nodiscard]] std::vector<typename PubSub::type> decode_topic(const mcap::Reader& recording, std::string_view topic) {
  std::vector<typename PubSub::type> out;
  std::uint16_t channel = 0;
  bool found = false;
  for (const auto& [id, c] : recording.channels()) {
    if (c.topic == topic) {
      channel = id;
      found = true;
    }
  }
  if (!found) return out;
  PubSub pubsub;
  for (const mcap::Message& m : recording.messages()) {
    if (m.channel_id != channel) continue;
    eprosima::fastrtps::rtps::SerializedPayload_t payload{static_cast<std::uint32_t>(m.data.size())};
    std::copy(m.data.begin(), m.data.end(), payload.data);
    payload.length = static_cast<std::uint32_t>(m.data.size());
    typename PubSub::type sample;
    if (!pubsub.deserialize(&payload, &sample)) throw std::runtime_error(std::string{topic} + ": undecodable sample");
    out.push_back(std::move(sample));
  }
  return out;
}

}  // namespace tt::test
