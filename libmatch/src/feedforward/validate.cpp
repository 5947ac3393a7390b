// SPDX-License-Identifier: GPL-3.0-or-later
#include "match/validate.hpp"

#include <algorithm>
#include <cmath>
#include <complex>
#include <cstddef>
#include <optional>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#include <Eigen/Eigenvalues>
#include <Eigen/LU>

#include "common/enum_names.hpp"
#include "frf/error.hpp"

namespace match::ffw {
namespace {

constexpr double kUnstableFactor = 1e3;  // docs/FORMATS.md §6
constexpr double kBoundFloor = 1e-9;     // of the largest nominal bound
// References within this of their peak magnitude from one sample to the last count as settled
// (SettledLoop): far below what moves a bound kept with SettledLoop's margin.
constexpr double kSettledTolerance = 1e-14;

// Rows of frf::kChainOutputs.
constexpr Eigen::Index kPosM = 0, kVelM = 1, kAccM = 2, kPosL = 3;
// Rows of the discretised plant used here.
constexpr Eigen::Index kOutPosM = 0, kOutVelM = 1, kOutPosL = 2, kOutVelL = 3, kOutAccL = 4;

/// The sampled plant's matrices with N states fixed at compile time (Eigen::Dynamic: any count).
/// The products of each sample are what a validation spends its time on, and identify's
/// prediction runs hundreds of two- and three-mass plants.
template <int N>
class Stepper {
 public:
  using State = Eigen::Matrix<double, N, 1>;
  Eigen::Matrix<double, N, N> Phi;
  State Gamma0;
  Eigen::Matrix<double, 5, N> C;
  Eigen::Matrix<double, 5, 1> D;

  explicit Stepper(const frf::DiscreteStateSpace& d)
      : Phi(d.Phi), Gamma0(d.Gamma0), C(d.C), D(d.D), next_(d.Phi.rows()) {}
  /// x ← Φ x + Γ₀ u (through a scratch state: no allocation at any size).
  void step(State& x, double u) {
    next_.noalias() = Phi * x;
    next_ += Gamma0 * u;
    x.swap(next_);
  }

 private:
  State next_;
};

/// f(std::integral_constant<int, N>{}) for N the state count of a two- or three-mass chain
/// (4 or 6), else for Eigen::Dynamic.
template <class F>
auto with_state_count(Eigen::Index states, F&& f) {
  switch (states) {
    case 4:
      return f(std::integral_constant<int, 4>{});
    case 6:
      return f(std::integral_constant<int, 6>{});
    default:
      return f(std::integral_constant<int, Eigen::Dynamic>{});
  }
}

/// The largest |x_i| of the sampled plant run open loop from rest under the held torques
/// `tau`: a nominal run of docs/FORMATS.md §6.
Eigen::VectorXd open_loop_bound(const frf::DiscreteStateSpace& d, const std::vector<double>& tau) {
  return with_state_count(d.Phi.rows(), [&](auto n) -> Eigen::VectorXd {
    Stepper<decltype(n)::value> stepper(d);
    using State = typename decltype(stepper)::State;
    State x = State::Zero(d.Phi.rows());
    State bound = State::Zero(d.Phi.rows());
    for (const double u : tau) {
      stepper.step(x, u);
      bound = bound.cwiseMax(x.cwiseAbs());
    }
    return bound;
  });
}

/// `plant` discretised at the servo period T, and the torques of its rigid-body nominal run:
/// J_m q̈ of `link_mid`, the rigid-body reference mid-interval (held torque).
SampledPlant sample_plant(const frf::StateSpace& plant, const std::vector<MotorReference>& link_mid,
                          double T) {
  plant.check_dimensions();
  if (plant.outputs() < 4) {
    throw frf::InputError("", 0, "plant", "needs the output rows pos_m, vel_m, acc_m, pos_l");
  }
  const double d_acc = plant.D(kAccM);
  if (!(std::isfinite(d_acc) && d_acc > 0.0)) {
    throw frf::InputError(
        "", 0, "plant",
        "the acc_m row needs a positive feed-through 1/J_m, got " + frf::format_double(d_acc));
  }
  // Link speed and acceleration from the pos_l row (C_l B = 0 for a mechanical plant).
  const Eigen::RowVectorXd c_l = plant.C.row(kPosL);
  frf::StateSpace s{plant.A, plant.B, Eigen::MatrixXd(5, plant.states()), Eigen::VectorXd(5)};
  s.C << plant.C.row(kPosM), plant.C.row(kVelM), c_l, c_l * plant.A, c_l * plant.A * plant.A;
  s.D << plant.D(kPosM), plant.D(kVelM), plant.D(kPosL), c_l.dot(plant.B), c_l * plant.A * plant.B;
  SampledPlant out{frf::discretise(s, T, frf::Hold::zoh), std::vector<double>(link_mid.size())};
  for (std::size_t k = 0; k < link_mid.size(); ++k) {
    out.nominal_torque[k] = link_mid[k].acceleration / d_acc;
  }
  return out;
}

/// What a calibration run records for the fit (docs/MATH.md §12).
struct Calibration {
  std::vector<double> c, delta, c_rate, delta_rate;
};

struct Run {
  ValidationResult result;
  Calibration calibration;
};

/// The state bounds of a run (docs/FORMATS.md §6): the rigid-body nominal run's, widened once by
/// a second nominal run, the plant open loop under this run's own feed-forward torque. A
/// feed-forward that excites modes the rigid-body torque leaves alone (a compensated inverse steps
/// its torque where the trajectory's highest derivative jumps) is not an instability. The second
/// run is made only once a state leaves the first bound: the torques are known for the whole run,
/// so the bound is the same as if it had been run first. The first is stepped only as far as the
/// test needs: its bound so far is at most the whole run's, so a state within kUnstableFactor of
/// it is within kUnstableFactor of the whole run's too, and a state beyond it steps it on (to the
/// end, if need be). A stable run's states stay within a few times the nominal's, which its first
/// hundreds of samples already reach: identify's prediction of 200 plants spent a quarter of its
/// time on the whole nominal runs.
template <int N>
class StateBound {
 public:
  using State = typename Stepper<N>::State;

  StateBound(const SampledPlant& plant, const std::vector<MotorReference>& mid)
      : plant_(plant),
        mid_(mid),
        nominal_(plant.d),
        x_(State::Zero(plant.d.Phi.rows())),
        raw_(State::Zero(plant.d.Phi.rows())),
        bound_(State::Zero(plant.d.Phi.rows())),
        limit_(State::Zero(plant.d.Phi.rows())) {}

  /// The first state of x beyond kUnstableFactor × its bound, or not finite; −1 when none is.
  Eigen::Index beyond(const State& x) {
    if (within(x)) return -1;
    while (next_ < plant_.nominal_torque.size() && !within(x)) step_nominal();
    if (within(x)) return -1;
    if (!with_feedforward_) widen();
    for (Eigen::Index i = 0; i < x.size(); ++i) {
      if (!(std::abs(x(i)) <= limit_(i))) return i;
    }
    return -1;
  }
  /// The bound of state i; the whole nominal run's once beyond() has found a state beyond it.
  double operator()(Eigen::Index i) const { return bound_(i); }
  /// kUnstableFactor × the bounds so far: at most the whole nominal run's.
  const State& limit() const { return limit_; }

 private:
  static constexpr std::size_t kChunk = 64;  // nominal samples stepped at a time

  bool within(const State& x) const { return (x.array().abs() <= limit_.array()).all(); }

  // The nominal run kChunk samples on, and the limits of its bound so far: kBoundFloor of the
  // largest bound as the least, and once the run is whole, 1 for a run that never moved.
  void step_nominal() {
    const std::size_t end = std::min(next_ + kChunk, plant_.nominal_torque.size());
    for (; next_ < end; ++next_) {
      nominal_.step(x_, plant_.nominal_torque[next_]);
      raw_ = raw_.cwiseMax(x_.cwiseAbs());
    }
    const double floor = kBoundFloor * raw_.maxCoeff();
    const bool whole = next_ == plant_.nominal_torque.size();
    bound_ =
        floor > 0.0 ? raw_.cwiseMax(floor).eval() : State::Constant(raw_.size(), whole ? 1.0 : 0.0);
    limit_ = kUnstableFactor * bound_;
  }

  void widen() {
    std::vector<double> tau_ff(mid_.size());
    for (std::size_t k = 0; k < mid_.size(); ++k) tau_ff[k] = mid_[k].torque;
    bound_ = bound_.cwiseMax(open_loop_bound(plant_.d, tau_ff));
    limit_ = kUnstableFactor * bound_;
    with_feedforward_ = true;
  }

  const SampledPlant& plant_;
  const std::vector<MotorReference>& mid_;
  Stepper<N> nominal_;
  State x_;    // the nominal run's state after next_ samples
  State raw_;  // its largest |x_i| so far
  State bound_;
  State limit_;
  std::size_t next_ = 0;
  bool with_feedforward_ = false;
};

void reserve(Run& run, std::size_t samples, bool calibrate, bool record) {
  if (calibrate) {
    for (auto* v : {&run.calibration.c, &run.calibration.delta, &run.calibration.c_rate,
                    &run.calibration.delta_rate}) {
      v->reserve(samples);
    }
  }
  ValidationSeries& s = run.result.series;
  if (record) {
    for (auto* v : {&s.t, &s.pos_l_ref, &s.pos_l, &s.vel_l_ref, &s.vel_l, &s.acc_l_ref, &s.acc_l,
                    &s.pos_m_ref, &s.pos_m, &s.tau_ff, &s.tau_m}) {
      v->reserve(samples);
    }
  }
}

using Outputs = Eigen::Matrix<double, 5, 1>;

/// The link's tracking errors at one sample into the maxima and the sums of squares.
void add_errors(const MotorReference& link, const Outputs& y, TrackingErrors& max,
                TrackingErrors& sq) {
  const double e_pos = link.position - y(kOutPosL);
  const double e_vel = link.velocity - y(kOutVelL);
  const double e_acc = link.acceleration - y(kOutAccL);
  max.angle_rad = std::max(max.angle_rad, std::abs(e_pos));
  max.speed_rad_s = std::max(max.speed_rad_s, std::abs(e_vel));
  max.acceleration_rad_s2 = std::max(max.acceleration_rad_s2, std::abs(e_acc));
  sq.angle_rad += e_pos * e_pos;
  sq.speed_rad_s += e_vel * e_vel;
  sq.acceleration_rad_s2 += e_acc * e_acc;
}

/// What the calibration fit reads at one sample: c, ċ and the errors Δ = −e, Δ̇ = −ė.
// NOLINTBEGIN(bugprone-easily-swappable-parameters): the motor reference, then the link reference,
// as the loop has them
void add_calibration(const MotorReference& ref, const MotorReference& link, const Outputs& y,
                     Calibration& cal) {
  // NOLINTEND(bugprone-easily-swappable-parameters)
  cal.c.push_back(ref.compliance);
  cal.delta.push_back(-(link.position - y(kOutPosL)));
  cal.c_rate.push_back(ref.compliance_rate);
  cal.delta_rate.push_back(-(link.velocity - y(kOutVelL)));
}

void add_series(double t, const MotorReference& ref, const MotorReference& link, double tau_ff,
                const Outputs& y, double u, ValidationSeries& s) {
  s.t.push_back(t);
  s.pos_l_ref.push_back(link.position);
  s.pos_l.push_back(y(kOutPosL));
  s.vel_l_ref.push_back(link.velocity);
  s.vel_l.push_back(y(kOutVelL));
  s.acc_l_ref.push_back(link.acceleration);
  s.acc_l.push_back(y(kOutAccL));
  s.pos_m_ref.push_back(ref.position);
  s.pos_m.push_back(y(kOutPosM));
  s.tau_ff.push_back(tau_ff);
  s.tau_m.push_back(u);
}

/// What a run reads at each sample: the motor reference and feed-forward at the sample and
/// mid-interval (the held torque's), and the link's reference.
struct RunReferences {
  const std::vector<MotorReference>& at_sample;
  const std::vector<MotorReference>& mid;
  const std::vector<MotorReference>& link;
  /// For a run that needs only its status and max angle error: the first sample from which the
  /// references stay as they are (SettledStop); none: the run goes to the end.
  std::optional<std::size_t> settled_from = std::nullopt;
};

/// The loop once its references have settled (docs/MATH.md §14): with z = (x, I), the plant's
/// state and the servo's integral before sample k, z_{k+1} = A z_k + b and the angle error
/// e_k = g·z_k + h (ServoOptions' loop, the references of one settled sample). With
/// A = V Λ V⁻¹, every |λ_i| < 1, and w = z − z* from the fixed point z*,
/// e_{k+j} = e* + Σ_i (g·v_i) (V⁻¹ w_k)_i λ_i^j, so no sample after k has |e| above
/// |e*| + Σ_i |g·v_i| |(V⁻¹ w_k)_i|, nor a state |x_i| above |z*_i| + Σ_l |V_il| |(V⁻¹ w_k)_l|.
/// A run that needs only its max angle error stops once these bounds say nothing later can
/// raise it or trip the instability test. Unusable (usable() false) for a loop that is not
/// stable or whose eigenvectors are too ill-conditioned to bound with.
template <int N>
class SettledLoop {
 public:
  static constexpr int Z = N == Eigen::Dynamic ? Eigen::Dynamic : N + 1;
  using State = typename Stepper<N>::State;

  /// The loop at the references of settled sample `at` of `refs`.
  SettledLoop(const Stepper<N>& d, const ServoOptions& servo, const RunReferences& refs,
              std::size_t at) {
    const MotorReference& ref = refs.at_sample[at];
    const MotorReference& mid = refs.mid[at];
    const MotorReference& link = refs.link[at];
    const Eigen::Index n = d.Phi.rows();
    const double T = servo.period_s();
    const ServoGains& k = servo.gains;
    // e_v = a x + c0; u = τ_ffw + α e_v + β I; I' = I + T e_v (Servo::step).
    const Eigen::Matrix<double, 1, N> a = -(k.k_p * d.C.row(kOutPosM) + d.C.row(kOutVelM));
    const double c0 = k.k_p * ref.position + ref.velocity;
    const double alpha = k.k_v * (1.0 + T / k.T_i);
    const double beta = k.k_v / k.T_i;
    const double u0 = mid.torque + alpha * c0;
    Eigen::Matrix<double, Z, Z> A(n + 1, n + 1);
    A.topLeftCorner(n, n) = d.Phi + alpha * d.Gamma0 * a;
    A.topRightCorner(n, 1) = beta * d.Gamma0;
    A.bottomLeftCorner(1, n) = T * a;
    A(n, n) = 1.0;
    Eigen::Matrix<double, Z, 1> b(n + 1);
    b.head(n) = d.Gamma0 * u0;
    b(n) = T * c0;
    g_.resize(n + 1);
    g_.head(n) = -(d.C.row(kOutPosL) + alpha * d.D(kOutPosL) * a).transpose();
    g_(n) = -beta * d.D(kOutPosL);
    const double h = link.position - d.D(kOutPosL) * u0;
    const Eigen::EigenSolver<Eigen::Matrix<double, Z, Z>> eig(A);
    if (eig.info() != Eigen::Success || !(eig.eigenvalues().array().abs() < kStableRadius).all()) {
      return;
    }
    V_ = eig.eigenvectors();
    const Eigen::PartialPivLU<Complex> lu(V_);
    V_inverse_ = lu.inverse();
    if (!(V_.norm() * V_inverse_.norm() < kMaxCondition)) return;
    fixed_ = (Eigen::Matrix<double, Z, Z>::Identity(n + 1, n + 1) - A).partialPivLu().solve(b);
    error_at_fixed_ = std::abs(g_.dot(fixed_) + h);
    gain_ = (V_.transpose() * g_.template cast<std::complex<double>>()).cwiseAbs();
    usable_ = fixed_.allFinite() && gain_.allFinite() && std::isfinite(error_at_fixed_);
  }

  bool usable() const { return usable_; }

  /// Whether no sample from the one with plant state x and `servo`'s integral before it on can
  /// raise `max_angle` or put a state beyond `limit` (with a relative margin for the rounding).
  bool settled(const State& x, const Servo& servo, double max_angle, const State& limit) const {
    const double integral = servo.integral();
    const Eigen::Index n = x.size();
    Eigen::Matrix<double, Z, 1> w(n + 1);
    w.head(n) = x - fixed_.head(n);
    w(n) = integral - fixed_(n);
    const Eigen::Matrix<double, Z, 1> modes =
        (V_inverse_ * w.template cast<std::complex<double>>()).cwiseAbs();
    if (!((error_at_fixed_ + gain_.dot(modes)) * kMargin < max_angle)) return false;
    const State states = fixed_.head(n).cwiseAbs() + (V_.topRows(n).cwiseAbs() * modes);
    return (states.array() * kMargin < limit.array()).all();
  }

 private:
  using Complex = Eigen::Matrix<std::complex<double>, Z, Z>;
  static constexpr double kStableRadius = 1.0 - 1e-9;
  static constexpr double kMaxCondition = 1e8;  // ‖V‖ ‖V⁻¹‖, Frobenius
  static constexpr double kMargin = 1.0 + 1e-6;

  Eigen::Matrix<double, Z, 1> g_;
  Complex V_;
  Complex V_inverse_;
  Eigen::Matrix<double, Z, 1> fixed_;
  Eigen::Matrix<double, Z, 1> gain_;
  double error_at_fixed_ = 0.0;
  bool usable_ = false;
};

/// When a run for its max angle error may stop (SettledLoop): checked every kEvery samples once
/// the references have settled, the loop's bounds made at the first check.
template <int N>
class SettledStop {
 public:
  SettledStop(const Stepper<N>& d, const ServoOptions& servo, const RunReferences& refs)
      : d_(d), servo_(servo), refs_(refs) {}

  /// Whether no sample from `next` on can raise `max_angle` or trip `bound`, x and `servo`
  /// being the plant's state and the servo before sample `next`.
  bool done(std::size_t next, const typename Stepper<N>::State& x, const Servo& servo,
            double max_angle, const StateBound<N>& bound) {
    if (!refs_.settled_from || next < *refs_.settled_from || next >= refs_.at_sample.size() ||
        next % kEvery != 0) {
      return false;
    }
    if (!loop_) {
      loop_.emplace(d_, servo_, refs_, next);
    }
    return loop_->usable() && loop_->settled(x, servo, max_angle, bound.limit());
  }

 private:
  static constexpr std::size_t kEvery = 64;

  const Stepper<N>& d_;
  const ServoOptions& servo_;
  const RunReferences& refs_;
  std::optional<SettledLoop<N>> loop_;
};

template <int N>
Run run_loop_with(const SampledPlant& plant, const RunReferences& refs, const ValidationOptions& o,
                  bool calibrate) {
  const double T = o.servo.period_s();
  const std::vector<MotorReference>& at_sample = refs.at_sample;
  const std::vector<MotorReference>& mid = refs.mid;
  const std::vector<MotorReference>& link = refs.link;
  const std::size_t samples = at_sample.size();

  Run run;
  ValidationResult& r = run.result;
  r.sample_rate_hz = o.servo.sample_rate_hz;
  r.duration_s = static_cast<double>(samples) * T;
  reserve(run, samples, calibrate, o.record);
  Stepper<N> d(plant.d);
  StateBound<N> bound(plant, mid);
  SettledStop<N> stop(d, o.servo, refs);
  Servo servo(o.servo);
  typename Stepper<N>::State x = Stepper<N>::State::Zero(plant.d.Phi.rows());
  Outputs y;
  TrackingErrors sq;
  for (std::size_t k = 0; k < samples; ++k) {
    y.noalias() = d.C * x;
    const MotorReference& ref = at_sample[k];
    const double u = servo.step({.pos_ref = ref.position,
                                 .vel_ref = ref.velocity,
                                 .pos_m = y(kOutPosM),
                                 .vel_m = y(kOutVelM),
                                 .torque_ff = mid[k].torque});
    y += d.D * u;
    add_errors(link[k], y, r.max_error, sq);
    if (calibrate) add_calibration(ref, link[k], y, run.calibration);
    if (o.record)
      add_series(static_cast<double>(k) * T, ref, link[k], mid[k].torque, y, u, r.series);
    d.step(x, u);
    r.samples = k + 1;
    if (const Eigen::Index i = bound.beyond(x); i >= 0) {
      r.status = ValidationStatus::unstable;
      r.reason = "state " + std::to_string(i) + " reached " + frf::format_double(x(i)) +
                 " (nominal bound " + frf::format_double(bound(i)) +
                 ") at t = " + frf::format_double(static_cast<double>(k + 1) * T) + " s";
      r.max_error = r.rms_error = {};
      return run;
    }
    if (stop.done(k + 1, x, servo, r.max_error.angle_rad, bound)) {
      r.max_error = {.angle_rad = r.max_error.angle_rad};  // the only figure it ran for
      return run;
    }
  }
  const auto n = static_cast<double>(samples);
  r.rms_error = {std::sqrt(sq.angle_rad / n), std::sqrt(sq.speed_rad_s / n),
                 std::sqrt(sq.acceleration_rad_s2 / n)};
  return run;
}

Run run_loop(const SampledPlant& plant, const RunReferences& refs, const ValidationOptions& o,
             bool calibrate) {
  return with_state_count(plant.d.Phi.rows(), [&](auto n) {
    return run_loop_with<decltype(n)::value>(plant, refs, o, calibrate);
  });
}

/// Least-squares y ≈ slope x + offset (offset = 0 when through_origin).
std::pair<double, double> fit_line(const std::vector<double>& x, const std::vector<double>& y,
                                   bool through_origin) {
  const auto n = static_cast<double>(x.size());
  double mx = 0.0, my = 0.0;
  if (!through_origin) {
    for (std::size_t i = 0; i < x.size(); ++i) {
      mx += x[i] / n;
      my += y[i] / n;
    }
  }
  double sxy = 0.0, sxx = 0.0;
  for (std::size_t i = 0; i < x.size(); ++i) {
    sxy += (x[i] - mx) * (y[i] - my);
    sxx += (x[i] - mx) * (x[i] - mx);
  }
  const double slope = sxx > 0.0 ? sxy / sxx : 0.0;
  return {slope, my - slope * mx};
}

}  // namespace

constexpr frfkit::EnumNames<CompensationMode, 3> kCompensationNames{
    {{{CompensationMode::none, "none"},
      {CompensationMode::angle, "angle"},
      {CompensationMode::angle_speed, "angle_speed"}}}};

std::string_view to_string(CompensationMode m) { return kCompensationNames.name(m); }

std::optional<CompensationMode> compensation_mode_from_string(std::string_view name) {
  return kCompensationNames.value(name);
}

constexpr frfkit::EnumNames<ValidationStatus, 2> kValidationStatusNames{
    {{{ValidationStatus::ok, "ok"}, {ValidationStatus::unstable, "unstable"}}}};

std::string_view to_string(ValidationStatus s) { return kValidationStatusNames.name(s); }

std::optional<ValidationStatus> validation_status_from_string(std::string_view name) {
  return kValidationStatusNames.value(name);
}

void ValidationOptions::validate() const {
  servo.validate();
  trajectory.validate();
  FeedforwardOptions{.kind = feedforward, .omega_c = omega_c}.validate();
  if (feedforward == FeedforwardKind::none && compensation != CompensationMode::none) {
    throw frf::InputError("", 0, "compensation", "needs an inverse model (feedforward none)");
  }
}

namespace {

/// `options`, checked, with the inverse the feed-forward needs.
const ValidationOptions& checked(const ValidationOptions& options,
                                 const std::optional<InverseModel>& inverse) {
  options.validate();
  if (options.feedforward != FeedforwardKind::none && !inverse) {
    throw frf::InputError(
        "", 0, "inverse",
        "feedforward " + std::string(to_string(options.feedforward)) + " needs an inverse model");
  }
  return options;
}

std::vector<MotorReference> sampled(const Feedforward& ff, double t0, double T,
                                    std::size_t samples) {
  std::vector<MotorReference> out(samples);
  ff.sample(t0, T, out);
  return out;
}

}  // namespace

TrackingRun::TrackingRun(const std::optional<InverseModel>& inverse,
                         const ValidationOptions& options)
    : options_(checked(options, inverse)),
      model_(inverse.value_or(TwoMassParams{})),
      trajectory_(options.trajectory) {
  const double T = options_.servo.period_s();
  const auto samples = static_cast<std::size_t>(
      std::llround((trajectory_.duration() + options_.trajectory.settle_s) / T));
  const Feedforward ff(trajectory_, model_,
                       {.kind = options_.feedforward, .omega_c = options_.omega_c});
  at_sample_ = sampled(ff, 0.0, T, samples);
  mid_ = sampled(ff, 0.5 * T, T, samples);
  const Feedforward link(trajectory_, TwoMassParams{}, {.kind = FeedforwardKind::none});
  link_ = sampled(link, 0.0, T, samples);
  link_mid_ = sampled(link, 0.5 * T, T, samples);
  // The first sample from which the references SettledLoop reads stay as they are: to within
  // kSettledTolerance of each one's largest magnitude over the run (the feed-forward's filters
  // decay exponentially, 1e-36 of their peak half a second after the move).
  const auto settled = [](const std::vector<MotorReference>& refs, double MotorReference::*field) {
    double peak = 0.0;
    for (const MotorReference& r : refs) peak = std::max(peak, std::abs(r.*field));
    const double last = refs.back().*field;
    std::size_t from = refs.size();
    while (from > 0 && std::abs(refs[from - 1].*field - last) <= kSettledTolerance * peak) --from;
    return from;
  };
  settled_from_ =
      std::max({settled(at_sample_, &MotorReference::position),
                settled(at_sample_, &MotorReference::velocity),
                settled(mid_, &MotorReference::torque), settled(link_, &MotorReference::position)});
}

ValidationResult TrackingRun::run_for_max_angle(const SampledPlant& plant_T) const {
  if (options_.compensation != CompensationMode::none || options_.record) return run(plant_T);
  return run_loop(plant_T, {at_sample_, mid_, link_, settled_from_}, options_, false).result;
}

SampledPlant TrackingRun::sample(const frf::StateSpace& plant) const {
  return sample_plant(plant, link_mid_, options_.servo.period_s());
}

ValidationResult TrackingRun::run(const SampledPlant& plant_T) const {
  const double T = options_.servo.period_s();
  if (options_.compensation == CompensationMode::none) {
    return run_loop(plant_T, {at_sample_, mid_, link_}, options_, false).result;
  }
  // docs/MATH.md §12: calibrate without compensation, fit, run with it.
  ValidationOptions quiet = options_;
  quiet.record = false;
  const Run calibration = run_loop(plant_T, {at_sample_, mid_, link_}, quiet, true);
  if (calibration.result.status != ValidationStatus::ok) {
    ValidationResult r = calibration.result;
    r.reason = "calibration run: " + r.reason;
    return r;
  }
  const Calibration& cal = calibration.calibration;
  const auto [alpha, beta] = fit_line(cal.c, cal.delta, false);
  FeedforwardOptions ff_options{.kind = options_.feedforward, .omega_c = options_.omega_c};
  CompensationRelation& rel = ff_options.compensation;
  rel = {.angle_slope = alpha, .angle_offset = beta, .speed_slope = alpha};
  if (options_.compensation == CompensationMode::angle_speed) {
    rel.speed_slope = fit_line(cal.c_rate, cal.delta_rate, true).first;
  }
  const Feedforward compensated(trajectory_, model_, ff_options);
  const std::size_t samples = at_sample_.size();
  const std::vector<MotorReference> at_sample = sampled(compensated, 0.0, T, samples);
  const std::vector<MotorReference> mid = sampled(compensated, 0.5 * T, T, samples);
  ValidationResult r = run_loop(plant_T, {at_sample, mid, link_}, options_, false).result;
  r.relation = rel;
  return r;
}

ValidationResult validate_tracking(const frf::StateSpace& plant,
                                   const std::optional<InverseModel>& inverse,
                                   const ValidationOptions& options) {
  return TrackingRun(inverse, options).run(plant);
}

}  // namespace match::ffw
