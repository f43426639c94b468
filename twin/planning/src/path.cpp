#include "tt/planning/path.hpp"

#include <algorithm>
#include <cmath>

namespace tt::planning {
namespace {

// Quintic Hermite basis on s in [0, 1] for one axis, with the end derivatives scaled by the duration.
struct Quintic {
  double c0, c1, c2, c3, c4, c5;
  double value(double s) const { return c0 + s * (c1 + s * (c2 + s * (c3 + s * (c4 + s * c5)))); }
  double d1(double s) const { return c1 + s * (2 * c2 + s * (3 * c3 + s * (4 * c4 + s * 5 * c5))); }
  double d2(double s) const { return 2 * c2 + s * (6 * c3 + s * (12 * c4 + s * 20 * c5)); }
};

Quintic quintic(double p0, double v0, double a0, double p1, double v1, double a1, double T) {
  // In s = t / T, derivatives scale by T and T^2.
  const double V0 = v0 * T, V1 = v1 * T, A0 = a0 * T * T, A1 = a1 * T * T;
  const double h = p1 - p0;
  return {p0,
          V0,
          A0 / 2,
          10 * h - 6 * V0 - 4 * V1 - 1.5 * A0 + 0.5 * A1,
          -15 * h + 8 * V0 + 7 * V1 + 1.5 * A0 - A1,
          6 * h - 3 * V0 - 3 * V1 - 0.5 * A0 + 0.5 * A1};
}

CentroidSample sample_quintic(const QuinticSegment& q, double tau, double T) {
  CentroidSample out;
  const double s = T > 0 ? std::clamp(tau / T, 0.0, 1.0) : 1.0;
  for (int axis = 0; axis < 3; ++axis) {
    if (T <= 0) {
      out.position[axis] = q.p1[axis];
      continue;
    }
    const Quintic c = quintic(q.p0[axis], q.v0[axis], q.a0[axis], q.p1[axis], q.v1[axis], q.a1[axis], T);
    out.position[axis] = c.value(s);
    out.velocity[axis] = c.d1(s) / T;
    out.acceleration[axis] = c.d2(s) / (T * T);
  }
  return out;
}

CentroidSample sample_periodic(const PeriodicSegment& p, double tau, double T) {
  const double s = T > 0 ? std::clamp(tau / T, 0.0, 1.0) : 0.0;
  const double dw = p.rate_end - p.rate_begin;
  // S(s) = 2.5 s^4 - 3 s^5 + s^6 integrates the minimum-jerk blend sigma(s) = 10 s^3 - 15 s^4 + 6 s^5.
  const double S = s * s * s * s * (2.5 - 3 * s + s * s);
  const double sigma = s * s * s * (10 - 15 * s + 6 * s * s);
  const double dsigma = 30 * s * s * (1 - 2 * s + s * s);
  const double phi = p.phase_begin + p.rate_begin * s * T + dw * T * S;
  const double phi_dot = p.rate_begin + dw * sigma;
  const double phi_ddot = T > 0 ? dw * dsigma / T : 0.0;
  const double c = std::cos(phi), sn = std::sin(phi);
  const Vec3 r_phi = -p.radius_a * sn + p.radius_b * c;     // dr/dphi
  const Vec3 r_phiphi = -p.radius_a * c - p.radius_b * sn;  // d2r/dphi2
  CentroidSample out;
  out.position = p.centre + p.radius_a * c + p.radius_b * sn;
  out.velocity = r_phi * phi_dot;
  out.acceleration = r_phiphi * phi_dot * phi_dot + r_phi * phi_ddot;
  return out;
}

}  // namespace

CentroidSample sample_segment(const Segment& segment, double tau) {
  return std::visit(
      [&](const auto& shape) {
        using Shape = std::decay_t<decltype(shape)>;
        if constexpr (std::is_same_v<Shape, QuinticSegment>) {
          return sample_quintic(shape, tau, segment.duration);
        } else {
          return sample_periodic(shape, tau, segment.duration);
        }
      },
      segment.shape);
}

void Path::append(double duration, std::variant<QuinticSegment, PeriodicSegment> shape, bool measured) {
  segments_.push_back({this->duration(), std::max(0.0, duration), std::move(shape), measured});
}

double Path::duration() const {
  return segments_.empty() ? 0.0 : segments_.back().t_begin + segments_.back().duration;
}

CentroidSample Path::sample(double t) const {
  if (segments_.empty()) return {};
  // Segments are few (a handful per goal): a linear scan from the back is cheaper than a search.
  auto it = std::find_if(segments_.rbegin(), segments_.rend(), [t](const Segment& s) { return t >= s.t_begin; });
  const Segment& seg = it == segments_.rend() ? segments_.front() : *it;
  CentroidSample out = sample_segment(seg, std::clamp(t - seg.t_begin, 0.0, seg.duration));
  if (t > duration() || t < 0.0) {
    out.velocity.setZero();  // held: at rest beyond either end
    out.acceleration.setZero();
  }
  return out;
}

}  // namespace tt::planning
