// libFuzzer target of tt::mcap::Reader::parse: any bytes give either McapError (not MCAP at all) or a Reader
// whose problems() say what is wrong; never a crash, a hang, an out-of-bounds read (AddressSanitizer) or
// undefined behaviour (UBSan). Beyond not crashing, what the reader promises of a file it calls intact is
// checked: every message is on a defined channel whose schema (if any) is defined, and the summary's
// statistics, when present, count the messages found.
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>

#include "tt/mcap/mcap.hpp"

namespace {

[[noreturn]] void broken(const char* what) {
  std::fprintf(stderr, "reader_fuzz: %s\n", what);
  std::abort();
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  try {
    const auto r = tt::mcap::Reader::parse(tt::mcap::ByteView{data, size});
    if (!r.intact()) return 0;
    for (const auto& m : r.messages()) {
      const auto channel = r.channels().find(m.channel_id);
      if (channel == r.channels().end()) broken("intact file with a message on an undefined channel");
      if (channel->second.schema_id != 0 && !r.schemas().contains(channel->second.schema_id)) {
        broken("intact file with a channel on an undefined schema");
      }
    }
    if (r.statistics() && r.statistics()->message_count != r.messages().size()) {
      broken("intact file whose statistics count other messages than it holds");
    }
  } catch (const tt::mcap::McapError&) {
    // not MCAP at all: the documented outcome
  }
  return 0;
}
