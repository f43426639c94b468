// tt-hydraulic-step: the step response of the hydraulic actuator model (defaults of HydraulicParams) on the
// paper's rig, measured from the twin itself; the figures in twin/dynamics/README.md come from this program.
// Prints: rise time (10-90 %), overshoot, 2 % settling time and steady-state error of a 10 mm step of
// actuator 0 at r = [0, 0, 0.4]; and the oil-column mode, measured with the valves closed (spools frozen at
// null) from the zero crossings of the vertical velocity after a small vertical kick, beside the estimate
// f = sqrt(3 k_oil / m) / (2 pi) of a rigid platform on three oil springs along near-vertical struts.

#include <cmath>
#include <cstdio>
#include <numbers>
#include <vector>
#include "tt/dynamics/simulator.hpp"

using namespace tt;
using namespace tt::dynamics;

namespace {

struct StepFigures {
  double rise_time{0}, overshoot{0}, settling_time{0}, final_error{0}, peak_pressure{0};
};

StepFigures step_response(Model model, double step) {
  Vec3 force;
  const State start = equilibrium_state(model, Vec3(0.0, 0.0, 0.4), &force);
  const Vec3 l0 = holding_command(model, start, force);
  const Vec3 l1 = l0 + Vec3(step, 0.0, 0.0);
  Simulator sim(model, start, CommandSchedule({0.0, 0.0}, {l0, l1}));
  const double dt = 1e-4;
  std::vector<double> t, l;
  double peak_pressure = 0.0;
  for (int n = 0; n <= 10000; ++n) {
    if (n > 0 && !sim.advance_to(n * dt).ok()) break;
    const Sample s = sim.sample();
    t.push_back(s.t);
    l.push_back(s.length[0] - l0[0]);
    peak_pressure = std::max(peak_pressure, s.pressure_a.maxCoeff());
  }
  StepFigures f{};
  double t10 = -1, t90 = -1, peak = 0;
  for (std::size_t i = 0; i < t.size(); ++i) {
    if (t10 < 0 && l[i] >= 0.1 * step) t10 = t[i];
    if (t90 < 0 && l[i] >= 0.9 * step) t90 = t[i];
    peak = std::max(peak, l[i]);
    if (std::abs(l[i] - step) > 0.02 * step) f.settling_time = t[i];
  }
  f.rise_time = t90 - t10;
  f.overshoot = (peak - step) / step;
  f.final_error = l.back() - step;
  f.peak_pressure = peak_pressure;
  return f;
}

double oil_column_frequency(Model model) {
  model.actuator.hydraulic.position_gain = 0.0;
  model.actuator.hydraulic.feedforward_gain = 0.0;
  model.actuator.hydraulic.coulomb_friction = 0.0;
  model.actuator.hydraulic.viscous_friction = 0.0;
  model.mechanism.spring_damping = 0.0;
  Vec3 force;
  State start = equilibrium_state(model, Vec3(0.0, 0.0, 0.4), &force);
  start.v_world.z() = 1e-4;
  Simulator sim(model, start, CommandSchedule::constant(holding_command(model, start, force)));
  const double dt = 2e-5;
  std::vector<double> crossings;
  double previous = start.v_world.z();
  for (int n = 1; n <= 10000; ++n) {
    if (!sim.advance_to(n * dt).ok()) break;
    const double vz = sim.state().v_world.z();
    if ((previous > 0.0) != (vz > 0.0)) crossings.push_back((n - 1) * dt + dt * previous / (previous - vz));
    previous = vz;
  }
  if (crossings.size() < 3) return 0.0;
  return 0.5 * static_cast<double>(crossings.size() - 1) / (crossings.back() - crossings.front());
}

}  // namespace

int main() {
  Model model{};
  model.actuator.kind = ActuatorKind::hydraulic;
  // Figures to print, not a real-time run: integrate far below the digits shown.
  model.integrator.relative_tolerance = 1e-10;
  model.integrator.absolute_tolerance_position = 1e-13;
  model.integrator.absolute_tolerance_velocity = 1e-11;
  model.integrator.absolute_tolerance_pressure = 1e-4;
  const HydraulicParams& h = model.actuator.hydraulic;
  const StepFigures f = step_response(model, 0.01);
  std::printf("hydraulic step response, 10 mm step of actuator 0 at r = [0, 0, 0.4] (defaults)\n");
  std::printf("  rise time 10-90 %%     %8.2f ms\n", 1e3 * f.rise_time);
  std::printf("  overshoot              %8.2f %%\n", 100.0 * f.overshoot);
  std::printf("  settling time (2 %%)    %8.2f ms\n", 1e3 * f.settling_time);
  std::printf("  error after 1 s        %8.2e m\n", f.final_error);
  std::printf("  peak p_A               %8.2f bar\n", f.peak_pressure / 1e5);

  // Oil-column stiffness of one cylinder at the stroke position of the start pose.
  const double l = 0.7894333922231106;
  const double x = l - model.mechanism.actuator.length_min;
  const double stroke = model.mechanism.actuator.length_max - model.mechanism.actuator.length_min;
  const double k_oil = h.bulk_modulus * (h.area_a() * h.area_a() / (h.dead_volume + h.area_a() * x) +
                                         h.area_b() * h.area_b() / (h.dead_volume + h.area_b() * (stroke - x)));
  const double cos_strut = 0.4 / l;  // the struts lean; only the vertical component carries a vertical motion
  const double estimate = std::sqrt(3.0 * k_oil * cos_strut * cos_strut / model.total_mass()) / (2.0 * std::numbers::pi);
  std::printf("oil column, valves closed, vertical mode at r = [0, 0, 0.4]\n");
  std::printf("  k_oil per cylinder     %8.3e N/m (springs: k = %.0f N/m)\n", k_oil, model.mechanism.k);
  std::printf("  measured frequency     %8.1f Hz\n", oil_column_frequency(model));
  std::printf("  estimate               %8.1f Hz (rigid plate on 3 oil springs, strut lean, no lateral springs)\n",
              estimate);
  return 0;
}
