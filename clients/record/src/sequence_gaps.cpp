#include "tt/record/sequence_gaps.hpp"

namespace tt::record {

void count_sample(SequenceGaps& gaps, const WriterGuid& writer, std::uint64_t sequence, bool before_start) {
  auto [it, first] = gaps.writers.try_emplace(writer, SequenceGaps::Range{sequence, sequence});
  if (first) return;
  SequenceGaps::Range& r = it->second;
  if (sequence > r.last) {
    if (before_start) {
      r.first = sequence;  // the baseline moves: nothing before it is counted
    } else {
      gaps.missed += sequence - r.last - 1;
    }
    r.last = sequence;
  } else if (sequence < r.last) {
    ++gaps.reordered;
    // Counted in a gap when the higher number came, and here after all.
    if (sequence > r.first && gaps.missed > 0) --gaps.missed;
  }
}

}  // namespace tt::record
