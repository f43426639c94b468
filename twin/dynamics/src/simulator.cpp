#include "tt/dynamics/simulator.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <utility>

#include <cvode/cvode.h>
#include <cvode/cvode_proj.h>
#include <nvector/nvector_serial.h>
#include <sundials/sundials_context.h>
#include <sunlinsol/sunlinsol_dense.h>
#include <sunmatrix/sunmatrix_dense.h>

#include "compiled_sundials_ops.hpp"
#include "fixed_dense_solver.hpp"
#include "tt/core/kinematics.hpp"

namespace tt::dynamics {

// ---------------------------------------------------------------------------------------------------------
// CommandSchedule

CommandSchedule::CommandSchedule(std::vector<double> t, std::vector<Vec3> length)
    : t_(std::move(t)), length_(std::move(length)) {
  if (t_.empty()) throw std::invalid_argument("commands: at least one knot is needed");
  if (t_.size() != length_.size())
    throw std::invalid_argument("commands: " + std::to_string(t_.size()) + " times but " +
                                std::to_string(length_.size()) + " length triples");
  for (std::size_t k = 0; k < t_.size(); ++k) {
    if (!std::isfinite(t_[k])) throw std::invalid_argument("commands: t[" + std::to_string(k) + "] is not finite");
    if (!length_[k].allFinite())
      throw std::invalid_argument("commands: l[" + std::to_string(k) + "] is not finite");
    if (k > 0 && t_[k] < t_[k - 1])
      throw std::invalid_argument("commands: t[" + std::to_string(k) + "] is before t[" + std::to_string(k - 1) + "]");
  }
  breakpoints_ = t_;
  breakpoints_.erase(std::unique(breakpoints_.begin(), breakpoints_.end()), breakpoints_.end());
}

CommandSchedule CommandSchedule::constant(const Vec3& length) { return CommandSchedule({0.0}, {length}); }

CommandSchedule CommandSchedule::ramp(double t0, const Vec3& length, const Vec3& rate) {
  if (!std::isfinite(t0) || !length.allFinite() || !rate.allFinite())
    throw std::invalid_argument("command: length and rate must be finite");
  return function([t0, length, rate](double t) { return CommandSample{length + rate * (t - t0), rate, Vec3::Zero()}; });
}

CommandSchedule CommandSchedule::function(Function f, std::vector<double> breakpoints) {
  if (!f) throw std::invalid_argument("commands: empty function");
  CommandSchedule s;
  s.function_ = std::move(f);
  std::sort(breakpoints.begin(), breakpoints.end());
  breakpoints.erase(std::unique(breakpoints.begin(), breakpoints.end()), breakpoints.end());
  s.breakpoints_ = std::move(breakpoints);
  return s;
}

CommandSample CommandSchedule::at(double t, double piece_probe) const {
  if (function_) return function_(t);
  if (t_.empty()) return {};
  // Piece k spans [t_k, t_{k+1}); before t_0 and after the last knot the command is held.
  const auto it = std::upper_bound(t_.begin(), t_.end(), piece_probe);
  if (it == t_.begin()) return {length_.front(), Vec3::Zero(), Vec3::Zero()};
  if (it == t_.end()) return {length_.back(), Vec3::Zero(), Vec3::Zero()};
  const auto k = static_cast<std::size_t>(it - t_.begin()) - 1;
  const double dt = t_[k + 1] - t_[k];
  const Vec3 rate = (length_[k + 1] - length_[k]) / dt;
  return {length_[k] + rate * (t - t_[k]), rate, Vec3::Zero()};
}

CommandSchedule ik_command_schedule(const Mechanism& mechanism, std::function<CentroidSample(double)> centroid_path,
                                    double length_scale) {
  if (!centroid_path) throw std::invalid_argument("commands: empty centroid path");
  if (!std::isfinite(length_scale) || length_scale <= 0.0)
    throw std::invalid_argument("commands: length scale must be finite and > 0");
  std::array<Vec3, 3> c{};
  for (int i = 0; i < 3; ++i) c[i] = mechanism.base_node(i) - mechanism.platform_node_local((i + 1) % 3);
  return CommandSchedule::function([c, path = std::move(centroid_path), length_scale](double t) {
    const CentroidSample r = path(t);
    CommandSample out{};
    for (int i = 0; i < 3; ++i) {
      const Vec3 a = r.position - c[i];
      const double l = a.norm();
      const Vec3 s = a / l;
      const double l_dot = s.dot(r.velocity);
      out.length[i] = l;
      out.rate[i] = l_dot;
      out.acceleration[i] = s.dot(r.acceleration) + (r.velocity.squaredNorm() - l_dot * l_dot) / l;
    }
    out.length *= length_scale;
    out.rate *= length_scale;
    out.acceleration *= length_scale;
    return out;
  });
}

// ---------------------------------------------------------------------------------------------------------
// Sample

Sample make_sample(const Model& model, const State& state, const CommandSample& command) {
  const Evaluation e = evaluate(model, state, command);
  Sample s{};
  s.t = state.t;
  s.r_world = state.r_world;
  s.q_world_platform = state.q_world_platform.normalized();
  s.euler_zyx = euler_zyx(e.A_world_platform);
  s.v_world = state.v_world;
  s.omega_body = state.omega_body;
  s.length = e.actuator_length;
  s.length_rate = e.actuator_rate;
  s.force = e.actuator_force;
  s.tension = cable_tensions(model, state, e);
  s.spring_length = e.spring_length;
  s.energy = mechanical_energy(model, state, command);
  s.pressure_a = state.pressure_a;
  s.pressure_b = state.pressure_b;
  s.command = command;
  return s;
}

// ---------------------------------------------------------------------------------------------------------
// Simulator

namespace {

// State vector layout: r(3) q_wxyz(4) v(3) omega_body(3) [p_a(3) p_b(3) spool(3)].
constexpr int rigid_body_size = 13;
constexpr int hydraulic_size = 22;

int state_size(const Model& model) {
  return model.actuator.kind == ActuatorKind::hydraulic ? hydraulic_size : rigid_body_size;
}

void pack(const State& s, double* y, int n) {
  for (int i = 0; i < 3; ++i) {
    y[i] = s.r_world[i];
    y[7 + i] = s.v_world[i];
    y[10 + i] = s.omega_body[i];
  }
  y[3] = s.q_world_platform.w();
  y[4] = s.q_world_platform.x();
  y[5] = s.q_world_platform.y();
  y[6] = s.q_world_platform.z();
  if (n == hydraulic_size) {
    for (int i = 0; i < 3; ++i) {
      y[13 + i] = s.pressure_a[i];
      y[16 + i] = s.pressure_b[i];
      y[19 + i] = s.spool[i];
    }
  }
}

State unpack(double t, const double* y, int n, const State& base) {
  State s = base;
  s.t = t;
  s.r_world = Vec3(y[0], y[1], y[2]);
  s.q_world_platform = Quat(y[3], y[4], y[5], y[6]);
  s.v_world = Vec3(y[7], y[8], y[9]);
  s.omega_body = Vec3(y[10], y[11], y[12]);
  if (n == hydraulic_size) {
    s.pressure_a = Vec3(y[13], y[14], y[15]);
    s.pressure_b = Vec3(y[16], y[17], y[18]);
    s.spool = Vec3(y[19], y[20], y[21]);
  }
  return s;
}

bool finite_state(const State& s) {
  return std::isfinite(s.t) && s.r_world.allFinite() && s.q_world_platform.coeffs().allFinite() &&
         s.v_world.allFinite() && s.omega_body.allFinite() && s.pressure_a.allFinite() &&
         s.pressure_b.allFinite() && s.spool.allFinite() && s.q_world_platform.norm() > 0.5;
}

}  // namespace

struct Simulator::Impl {
  Model model;
  State state;
  CommandSchedule commands;
  int n{rigid_body_size};
  double piece_probe{0.0};  // a time inside the command piece of the current interval
  bool needs_reinit{true};
  bool initialised{false};
  bool provisional{false};  // the command came from set_command(): its future is not known
  std::vector<SlackEvent> events{};
  SolverStatistics done{};  // counts of integrator runs before the last re-initialisation

  SUNContext context{nullptr};
  void* cvode{nullptr};
  N_Vector y{nullptr};
  N_Vector abstol{nullptr};
  SUNMatrix jacobian{nullptr};
  SUNLinearSolver solver{nullptr};

  Impl(Model m, const State& initial, CommandSchedule c) : model(std::move(m)), state(initial), commands(std::move(c)) {
    validate(model);
    if (!finite_state(initial)) throw std::invalid_argument("initial state: every field must be finite");
    n = state_size(model);
    state.q_world_platform.normalize();
    if (SUNContext_Create(nullptr, &context) != 0) throw std::runtime_error("SUNContext_Create failed");
    y = N_VNew_Serial(n, context);
    abstol = N_VNew_Serial(n, context);
    jacobian = SUNDenseMatrix(n, n, context);
    solver = detail::make_fixed_dense_solver(n, context);
    if (solver == nullptr) solver = SUNLinSol_Dense(y, jacobian, context);
    cvode = CVodeCreate(CV_BDF, context);
    if (y == nullptr || abstol == nullptr || jacobian == nullptr || solver == nullptr || cvode == nullptr) {
      release();
      throw std::runtime_error("SUNDIALS allocation failed");
    }
    // Before CVodeInit, which clones its work vectors from y (and its saved Jacobian from `jacobian`).
    detail::use_compiled_vector_ops(y);
    detail::use_compiled_vector_ops(abstol);
    detail::use_compiled_matrix_ops(jacobian);
    const IntegratorOptions& o = model.integrator;
    double* atol = N_VGetArrayPointer(abstol);
    for (int i = 0; i < 7; ++i) atol[i] = o.absolute_tolerance_position;
    for (int i = 7; i < 13; ++i) atol[i] = o.absolute_tolerance_velocity;
    if (n == hydraulic_size) {
      for (int i = 13; i < 19; ++i) atol[i] = o.absolute_tolerance_pressure;
      for (int i = 19; i < 22; ++i) atol[i] = o.absolute_tolerance_spool;
    }
    piece_probe = state.t;
    if (model.actuator.kind == ActuatorKind::rigid)
      state = project_velocity(model, state, commands.at(state.t, next_probe(state.t)).rate);
  }

  ~Impl() { release(); }
  Impl(const Impl&) = delete;
  Impl& operator=(const Impl&) = delete;

  void release() {
    if (cvode != nullptr) CVodeFree(&cvode);
    if (solver != nullptr) SUNLinSolFree(solver);
    if (jacobian != nullptr) SUNMatDestroy(jacobian);
    if (y != nullptr) N_VDestroy(y);
    if (abstol != nullptr) N_VDestroy(abstol);
    if (context != nullptr) SUNContext_Free(&context);
    solver = nullptr;
    jacobian = nullptr;
    y = abstol = nullptr;
  }

  // CVODE evaluates at one t several times (the Newton iterations, the 22 columns of a difference-quotient
  // Jacobian, the root function): the command there, a path through the IK with its trigonometry, is computed
  // once. The cache is keyed by t and the piece, and dropped when the schedule is replaced.
  [[nodiscard]] CommandSample command_at(double t) const {
    if (!(t == cached_command_t && piece_probe == cached_command_probe)) {
      cached_command = commands.at(t, piece_probe);
      cached_command_t = t;
      cached_command_probe = piece_probe;
    }
    return cached_command;
  }
  mutable CommandSample cached_command{};
  mutable double cached_command_t{std::numeric_limits<double>::quiet_NaN()};
  mutable double cached_command_probe{std::numeric_limits<double>::quiet_NaN()};

  // ---- CVODE callbacks
  static int rhs(double t, N_Vector yv, N_Vector ydot, void* user) {
    auto* self = static_cast<Impl*>(user);
    const double* yy = N_VGetArrayPointer(yv);
    double* dy = N_VGetArrayPointer(ydot);
    const State s = unpack(t, yy, self->n, self->state);
    const Evaluation e = evaluate(self->model, s, self->command_at(t));
    const Eigen::Vector4d q_dot = quaternion_rate(s.q_world_platform, s.omega_body);
    for (int i = 0; i < 3; ++i) {
      dy[i] = s.v_world[i];
      dy[7 + i] = e.v_dot_world[i];
      dy[10 + i] = e.omega_dot_body[i];
    }
    for (int i = 0; i < 4; ++i) dy[3 + i] = q_dot[i];
    if (self->n == hydraulic_size) {
      for (int i = 0; i < 3; ++i) {
        dy[13 + i] = e.pressure_a_rate[i];
        dy[16 + i] = e.pressure_b_rate[i];
        dy[19 + i] = e.spool_rate[i];
      }
    }
    for (int i = 0; i < self->n; ++i)
      if (!std::isfinite(dy[i])) return 1;  // recoverable: CVODE retries with a smaller step
    return 0;
  }

  static int roots(double t, N_Vector yv, double* g, void* user) {
    auto* self = static_cast<Impl*>(user);
    const State s = unpack(t, N_VGetArrayPointer(yv), self->n, self->state);
    const Evaluation e = evaluate(self->model, s, self->command_at(t));
    const Vec3 tension = cable_tensions(self->model, s, e);
    for (int i = 0; i < 3; ++i) g[i] = tension[i] - self->model.mechanism.cable_tension_min;
    return 0;
  }

  // The quaternion is projected back onto |q| = 1 after every step (CVODE's projection, BDF only), and so is
  // the local error estimate (its component along q is removed).
  static int project(double /*t*/, N_Vector yv, N_Vector corr, double /*eps*/, N_Vector err, void* /*user*/) {
    double* yy = N_VGetArrayPointer(yv);
    double* c = N_VGetArrayPointer(corr);
    const int n = static_cast<int>(N_VGetLength(yv));
    for (int i = 0; i < n; ++i) c[i] = 0.0;
    Eigen::Map<Eigen::Vector4d> q(yy + 3);
    const double norm = q.norm();
    if (!(norm > 0.0) || !std::isfinite(norm)) return 1;
    const Eigen::Vector4d unit = q / norm;
    Eigen::Map<Eigen::Vector4d>(c + 3) = unit - q;
    if (err != nullptr) {
      Eigen::Map<Eigen::Vector4d> e(N_VGetArrayPointer(err) + 3);
      e -= unit.dot(e) * unit;
    }
    return 0;
  }

  // ---- integration

  [[nodiscard]] double next_stop(double t_now, double t_target) const {
    double stop = t_target;
    const double eps = 1e-14 * (1.0 + std::abs(t_now));
    for (double b : commands.breakpoints())
      if (b > t_now + eps) {
        stop = std::min(stop, b);
        break;
      }
    for (const auto& push : model.pushes) {
      if (push.window_start > t_now + eps) stop = std::min(stop, push.window_start);
      if (push.window_end > t_now + eps) stop = std::min(stop, push.window_end);
    }
    return stop;
  }

  // A time strictly inside the interval the integrator runs through next.
  [[nodiscard]] double next_probe(double t_now) const {
    const double stop = next_stop(t_now, std::numeric_limits<double>::infinity());
    return std::isfinite(stop) ? 0.5 * (t_now + stop) : t_now + 1.0;
  }

  // The counters of the current CVODE run added to `s` (they restart at every re-initialisation).
  void add_current_counts(SolverStatistics& s) const {
    long v = 0;
    CVodeGetNumSteps(cvode, &v);
    s.steps += v;
    CVodeGetNumRhsEvals(cvode, &v);
    s.rhs_evaluations += v;
    CVodeGetNumJacEvals(cvode, &v);
    s.jacobian_evaluations += v;
    CVodeGetNumLinRhsEvals(cvode, &v);
    s.jacobian_rhs_evaluations += v;
    CVodeGetNumGEvals(cvode, &v);
    s.root_evaluations += v;
    CVodeGetNumErrTestFails(cvode, &v);
    s.error_test_failures += v;
    CVodeGetNumNonlinSolvConvFails(cvode, &v);
    s.nonlinear_convergence_failures += v;
  }

  void accumulate() {
    if (initialised) add_current_counts(done);
  }

  [[nodiscard]] SolverStatistics statistics() const {
    SolverStatistics s = done;
    if (!initialised) return s;
    add_current_counts(s);
    CVodeGetLastStep(cvode, &s.last_step);
    CVodeGetLastOrder(cvode, &s.last_order);
    return s;
  }

  std::string reinit() {
    accumulate();
    pack(state, N_VGetArrayPointer(y), n);
    const IntegratorOptions& o = model.integrator;
    int flag = 0;
    if (!initialised) {
      flag = CVodeInit(cvode, &Impl::rhs, state.t, y);
      if (flag == CV_SUCCESS) flag = CVodeSetUserData(cvode, this);
      if (flag == CV_SUCCESS) flag = CVodeSVtolerances(cvode, o.relative_tolerance, abstol);
      if (flag == CV_SUCCESS) flag = CVodeSetLinearSolver(cvode, solver, jacobian);
      if (flag == CV_SUCCESS) flag = CVodeSetMaxNumSteps(cvode, o.max_steps_per_advance);
      if (flag == CV_SUCCESS && o.max_step > 0.0) flag = CVodeSetMaxStep(cvode, o.max_step);
      if (flag == CV_SUCCESS && o.detect_slack) flag = CVodeRootInit(cvode, 3, &Impl::roots);
      if (flag == CV_SUCCESS) flag = CVodeSetProjFn(cvode, &Impl::project);
      if (flag == CV_SUCCESS) flag = CVodeSetNoInactiveRootWarn(cvode);
      initialised = flag == CV_SUCCESS;
    } else {
      flag = CVodeReInit(cvode, state.t, y);
      ++done.reinitialisations;
    }
    if (flag != CV_SUCCESS) return std::string("CVODE set-up failed: ") + CVodeGetReturnFlagName(flag);
    needs_reinit = false;
    return {};
  }

  // Whether the commanded rate enters the right-hand side, so that a jump in it (at a knot of a piecewise
  // linear schedule, at every set_command of the DDS twin) is a discontinuity CVODE must not step across:
  // the rigid constraint, and the hydraulic valve's rate feed-forward K_ff. (The servo's force sees only the
  // length: a rate jump is a kink there, which the error control handles at no extra cost; measured.)
  [[nodiscard]] bool rate_enters_rhs() const {
    return model.actuator.kind == ActuatorKind::rigid ||
           (model.actuator.kind == ActuatorKind::hydraulic && model.actuator.hydraulic.feedforward_gain != 0.0);
  }

  AdvanceResult advance_to(double t_target) {
    AdvanceResult result{};
    if (!std::isfinite(t_target) || t_target < state.t) {
      result.status = AdvanceResult::Status::invalid_request;
      result.message = "advance_to: target time must be finite and not before the current time";
      return result;
    }
    while (state.t < t_target) {
      const double t_now = state.t;
      // The integrator runs freely (outputs are interpolated) up to the next breakpoint of the command or
      // edge of a push; with a provisional command (set_command) the future is unknown, so it stops at t.
      double boundary = next_stop(t_now, std::numeric_limits<double>::infinity());
      if (provisional) boundary = std::min(boundary, t_target);
      const double stop = std::min(boundary, t_target);
      const double probe = std::isfinite(boundary) ? 0.5 * (t_now + boundary) : t_now + 1.0;
      if (probe != piece_probe) {
        // Entering a new piece: the rigid constraint needs consistent velocities, and a jump in the command
        // (or a push edge) is a new initial value problem rather than something to step across.
        const CommandSample before = command_at(t_now);
        piece_probe = probe;
        const CommandSample after = command_at(t_now);
        const bool jump = !(before.length - after.length).isZero(1e-12) ||
                          (rate_enters_rhs() && !(before.rate - after.rate).isZero(1e-12));
        if (jump || edge_of_push(t_now)) needs_reinit = true;
        if (model.actuator.kind == ActuatorKind::rigid && needs_reinit)
          state = project_velocity(model, state, after.rate);
      }
      if (needs_reinit || !initialised) {
        if (std::string msg = reinit(); !msg.empty()) {
          result.status = AdvanceResult::Status::integration_failed;
          result.message = msg;
          return result;
        }
      }
      if (stop - t_now <= 1e-13 * (1.0 + std::abs(t_now))) {
        state.t = stop;  // an interval too short to integrate across
        continue;
      }
      // Reached stop times are forgotten by CVODE, so the boundary is set before every call.
      CVodeSetStopTime(cvode, std::isfinite(boundary) ? boundary : std::numeric_limits<double>::max());
      double t_reached = t_now;
      while (true) {
        const int flag = CVode(cvode, stop, y, &t_reached, CV_NORMAL);
        state = unpack(t_reached, N_VGetArrayPointer(y), n, state);
        if (flag == CV_ROOT_RETURN) {
          int found[3] = {0, 0, 0};
          CVodeGetRootInfo(cvode, found);
          for (int i = 0; i < 3; ++i)
            if (found[i] != 0) {
              const SlackEvent event{t_reached, i, found[i] < 0};
              events.push_back(event);
              result.slack_events.push_back(event);
            }
          if (t_reached >= stop) break;
          continue;
        }
        if (flag < 0) {
          result.status = AdvanceResult::Status::integration_failed;
          result.message = std::string("CVODE failed at t = ") + std::to_string(t_reached) + " s: " +
                           CVodeGetReturnFlagName(flag);
          needs_reinit = true;
          return result;
        }
        break;
      }
      state.t = stop;
    }
    state.q_world_platform.normalize();
    return result;
  }

  [[nodiscard]] bool edge_of_push(double t) const {
    const double eps = 1e-12 * (1.0 + std::abs(t));
    return std::any_of(model.pushes.begin(), model.pushes.end(), [&](const TimedWrench& p) {
      return std::abs(p.window_start - t) < eps || std::abs(p.window_end - t) < eps;
    });
  }

  void set_commands(CommandSchedule c, bool is_provisional) {
    provisional = is_provisional;
    // The integrator may have stepped past the current time with the old command: restart from here.
    if (initialised) {
      double t_internal = state.t;
      CVodeGetCurrentTime(cvode, &t_internal);
      if (t_internal > state.t + 1e-14 * (1.0 + std::abs(state.t))) needs_reinit = true;
    }
    const CommandSample before = command_at(state.t);
    commands = std::move(c);
    cached_command_t = std::numeric_limits<double>::quiet_NaN();
    piece_probe = next_probe(state.t);
    const CommandSample after = command_at(state.t);
    if (!(before.length - after.length).isZero(1e-12)) needs_reinit = true;
    if (rate_enters_rhs() && !(before.rate - after.rate).isZero(1e-12)) needs_reinit = true;
    if (model.actuator.kind == ActuatorKind::rigid && !(before.rate - after.rate).isZero(1e-12)) {
      state = project_velocity(model, state, after.rate);
      needs_reinit = true;
    }
  }
};

Simulator::Simulator(Model model, const State& initial, CommandSchedule commands)
    : impl_(std::make_unique<Impl>(std::move(model), initial, std::move(commands))) {}
Simulator::~Simulator() = default;
Simulator::Simulator(Simulator&&) noexcept = default;
Simulator& Simulator::operator=(Simulator&&) noexcept = default;

void Simulator::set_commands(CommandSchedule commands) { impl_->set_commands(std::move(commands), false); }

void Simulator::set_command(const Vec3& length, const Vec3& rate) {
  impl_->set_commands(CommandSchedule::ramp(impl_->state.t, length, rate), true);
}

AdvanceResult Simulator::advance_to(double t) { return impl_->advance_to(t); }

void Simulator::reset(const State& state) {
  if (!finite_state(state)) throw std::invalid_argument("reset: every field of the state must be finite");
  impl_->state = state;
  impl_->state.q_world_platform.normalize();
  impl_->piece_probe = impl_->next_probe(state.t);
  if (impl_->model.actuator.kind == ActuatorKind::rigid)
    impl_->state = project_velocity(impl_->model, impl_->state, impl_->command_at(state.t).rate);
  impl_->needs_reinit = true;
}

const Model& Simulator::model() const { return impl_->model; }
const State& Simulator::state() const { return impl_->state; }
CommandSample Simulator::command() const { return impl_->command_at(impl_->state.t); }
Sample Simulator::sample() const { return make_sample(impl_->model, impl_->state, command()); }
const std::vector<SlackEvent>& Simulator::slack_events() const { return impl_->events; }
SolverStatistics Simulator::statistics() const { return impl_->statistics(); }

}  // namespace tt::dynamics
