#pragma once

#include <stdexcept>

namespace tt::dds {

/// A DDS entity could not be created or configured (missing profile, bad QoS, transport failure). Thrown
/// at set-up only; the periodic path reports failures as return values.
class DdsError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

}  // namespace tt::dds
