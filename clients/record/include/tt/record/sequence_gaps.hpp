#pragma once
// What a reader never got, from the writers' RTPS sequence numbers (pure: no DDS types).
//
// A DDS writer numbers its samples 1, 2, 3, ... and every sample a reader takes names its writer and number
// (SampleInfo::sample_identity). A number skipped between two taken samples of one writer is a sample the
// reader lost: dropped by the transport (best effort), overwritten in the reader's keep-last history before it
// was taken, or given up by the writer (reliable keep-last). What this cannot see: samples published before
// the first one taken from a writer (the reader was not there yet) and after the last one (nothing comes
// after them to show the gap). Samples published before the recording started (transient-local history
// delivered on matching) set the baseline without counting: the writer's history keeps only the latest of
// each instance by design.

#include <array>
#include <cstdint>
#include <map>

namespace tt::record {

/// A writer's GUID as its 16 bytes (prefix and entity id).
using WriterGuid = std::array<std::uint8_t, 16>;

struct SequenceGaps {
  struct Range {
    std::uint64_t first;  ///< the first sequence number counted from (the baseline)
    std::uint64_t last;   ///< the highest taken
  };
  std::map<WriterGuid, Range> writers;
  std::uint64_t missed{0};     ///< sequence numbers skipped between taken samples
  std::uint64_t reordered{0};  ///< samples taken after a higher number of their writer (their gap was undone)
};

/// Counts a sample of `writer` numbered `sequence`. `before_start`: published before the recording started
/// (baseline only, no gap counted).
void count_sample(SequenceGaps& gaps, const WriterGuid& writer, std::uint64_t sequence, bool before_start);

}  // namespace tt::record
