// SPDX-License-Identifier: GPL-3.0-or-later
#include "match/feedforward.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <stdexcept>
#include <string>
#include <utility>

#include <Eigen/LU>
#include <unsupported/Eigen/MatrixFunctions>

#include "common/enum_names.hpp"
#include "frf/error.hpp"

namespace match::ffw {
namespace {

constexpr int kMaxPhi = 16;

/// A signal of the cascade as a linear form: Σ z_i · state_i + Σ φ_k · φ_l⁽ᵏ⁾ + constant.
struct Form {
  std::vector<double> z;
  std::array<double, kMaxPhi> phi{};
  double constant = 0.0;
};

Form operator+(Form a, const Form& b) {
  a.z.resize(std::max(a.z.size(), b.z.size()), 0.0);
  for (std::size_t i = 0; i < b.z.size(); ++i) a.z[i] += b.z[i];
  for (std::size_t k = 0; k < a.phi.size(); ++k) a.phi[k] += b.phi[k];
  a.constant += b.constant;
  return a;
}

Form operator*(double s, Form a) {
  for (double& v : a.z) v *= s;
  for (double& v : a.phi) v *= s;
  a.constant *= s;
  return a;
}

Form operator-(Form a, const Form& b) { return std::move(a) + (-1.0) * b; }

/// The cascade of first-order lags being built: state i obeys ż_i = rows[i].
class Cascade {
 public:
  static Form phi(int k) {
    Form f;
    f.phi[static_cast<std::size_t>(k)] = 1.0;
    return f;
  }

  /// d/dt of a form: the states through their ODEs, φ⁽ᵏ⁾ → φ⁽ᵏ⁺¹⁾.
  Form derivative(const Form& f) const {
    Form d;
    for (std::size_t i = 0; i < f.z.size(); ++i) {
      if (f.z[i] != 0.0) d = std::move(d) + f.z[i] * rows_[i];
    }
    if (f.phi.back() != 0.0) throw std::logic_error("Feedforward: derivative order overflow");
    for (std::size_t k = 0; k + 1 < f.phi.size(); ++k) d.phi[k + 1] += f.phi[k];
    return d;
  }

  /// y = u / (d s + k): a new state with d ẏ = u − k y, or the static gain u/k when d = 0.
  Form lag(const Form& u, double k, double d) {
    if (d == 0.0) return (1.0 / k) * u;
    const std::size_t i = rows_.size();
    Form y;
    y.z.assign(i + 1, 0.0);
    y.z[i] = 1.0;
    rows_.push_back((1.0 / d) * u - (k / d) * y);
    return y;
  }

  /// ω²/(s + ω²) twice after a derivative: Eq. 3.9 as printed (docs/MATH.md §11).
  Form smoothed_derivative(const Form& x, double omega_c) {
    const double w2 = omega_c * omega_c;
    return lag(lag(derivative(x), 1.0, 1.0 / w2), 1.0, 1.0 / w2);
  }

  const std::vector<Form>& rows() const { return rows_; }

 private:
  std::vector<Form> rows_;
};

/// Motor-side outputs of one inverse model driven by the link signal x.
struct Inverse {
  Form position, velocity, acceleration, torque;
};

// docs/MATH.md §9 (exact) and §11 / thesis Eq. 3.7 (thesis), two-mass.
Inverse two_mass_inverse(Cascade& c, const Form& x, const TwoMassParams& p,
                         const FeedforwardOptions& o) {
  const Form acc_l = c.derivative(c.derivative(x));
  Inverse r;
  r.position = x + c.lag(p.J_g * acc_l, p.k_g, p.d_g);  // φ_m = φ_l + F_g φ̈_l
  if (o.kind == FeedforwardKind::thesis) {
    r.velocity = c.smoothed_derivative(r.position, o.omega_c);
    r.acceleration = c.smoothed_derivative(r.velocity, o.omega_c);
  } else {
    r.velocity = c.derivative(r.position);
    r.acceleration = c.derivative(r.velocity);
  }
  r.torque = p.J_m * r.acceleration + p.J_g * acc_l;
  return r;
}

// docs/MATH.md §9 (exact) and §11 / thesis Eq. 3.8 (thesis), three-mass.
Inverse three_mass_inverse(Cascade& c, const Form& x, const ThreeMassParams& p,
                           const FeedforwardOptions& o) {
  const bool thesis = o.kind == FeedforwardKind::thesis;
  const Form acc_l = c.derivative(c.derivative(x));
  const Form pos_g = x + c.lag(p.J_l * acc_l, p.k_l, p.d_l);  // φ_g = φ_l + F_l φ̈_l
  const Form acc_g = thesis
                         ? c.smoothed_derivative(c.smoothed_derivative(pos_g, o.omega_c), o.omega_c)
                         : c.derivative(c.derivative(pos_g));
  Inverse r;
  // φ_m = φ_g + F_g' (J_g φ̈_g + J_l φ̈_l)
  r.position = pos_g + c.lag(p.J_g * acc_g + p.J_l * acc_l, p.k_g, p.d_g);
  if (thesis) {
    r.velocity = c.smoothed_derivative(r.position, o.omega_c);
    r.acceleration = c.smoothed_derivative(r.velocity, o.omega_c);
  } else {
    r.velocity = c.derivative(r.position);
    r.acceleration = c.derivative(r.velocity);
  }
  r.torque = p.J_m * r.acceleration + p.J_g * acc_g + p.J_l * acc_l;
  return r;
}

Inverse build_inverse(Cascade& c, const Form& x, const InverseModel& model,
                      const FeedforwardOptions& o) {
  if (o.kind == FeedforwardKind::none) {
    Inverse r;
    r.position = x;
    r.velocity = c.derivative(x);
    r.acceleration = c.derivative(r.velocity);
    return r;  // torque 0
  }
  if (const auto* two = std::get_if<TwoMassParams>(&model)) {
    return two_mass_inverse(c, x, *two, o);
  }
  return three_mass_inverse(c, x, std::get<ThreeMassParams>(model), o);
}

int highest_order(const Form& f) {
  for (int k = kMaxPhi - 1; k >= 0; --k) {
    if (f.phi[static_cast<std::size_t>(k)] != 0.0) return k;
  }
  return -1;
}

/// The distinct subset sums T_S of the windows within [0, duration]: the breakpoints of the
/// piecewise-polynomial trajectory (docs/MATH.md §10).
std::vector<double> breakpoints(const Trajectory& traj) {
  std::vector<double> sums{0.0};
  for (const double w : traj.windows()) {
    const std::size_t count = sums.size();
    for (std::size_t i = 0; i < count; ++i) sums.push_back(sums[i] + w);
  }
  std::sort(sums.begin(), sums.end());
  const double tol = 1e-12 * traj.duration();
  std::vector<double> out;
  for (const double s : sums) {
    if (out.empty() || s - out.back() > tol) out.push_back(s);
  }
  out.back() = traj.duration();
  return out;
}

constexpr int kOutputs = Feedforward::kOutputs;

/// The cascade of one feed-forward and its outputs (MotorReference's order) as forms.
struct Realisation {
  Cascade cascade;
  std::array<Form, kOutputs> outputs;
};

/// The uncompensated model gives c; with a relation a second model runs on s = φ_l − γ c
/// (γ = speed_slope), and its position gets −(α − γ) c − β on top, so its input is
/// φ_l − α c − β in angle and φ_l⁽ᵏ⁾ − γ c⁽ᵏ⁾ in every derivative (docs/MATH.md §12).
Realisation realise(const InverseModel& model, const FeedforwardOptions& o) {
  Realisation re;
  Cascade& cascade = re.cascade;
  const Form link = Cascade::phi(0);
  Inverse inv = build_inverse(cascade, link, model, o);
  const Form c = link - inv.position;
  const Form c_rate = cascade.derivative(c);
  const CompensationRelation& rel = o.compensation;
  if (!rel.identity()) {
    inv = build_inverse(cascade, link - rel.speed_slope * c, model, o);
    inv.position = inv.position - (rel.angle_slope - rel.speed_slope) * c;
    inv.position.constant -= rel.angle_offset;
  }
  re.outputs = {inv.position, inv.velocity, inv.acceleration, inv.torque, c, c_rate};
  return re;
}

/// Φ = (φ⁽⁰⁾ … φ⁽ⁿ⁾) for n windows; φ⁽ⁿ⁾ is piecewise constant, so nothing may need a higher
/// order. Throws frf::InputError("", 0, "extra_smoothing", …) otherwise.
void check_smoothness(const Realisation& re, int n) {
  int needed = 0;
  for (const Form& row : re.cascade.rows()) needed = std::max(needed, highest_order(row));
  for (const Form& f : re.outputs) needed = std::max(needed, highest_order(f));
  if (needed > n) {
    throw frf::InputError(
        "", 0, "extra_smoothing",
        "the inverse model needs the trajectory's derivative of order " + std::to_string(needed) +
            ", which exists only with extra_smoothing ≥ " + std::to_string(needed - 4));
  }
}

/// Particular solution of ż = A z + B Φ for polynomial Φ: z_p = −Σ_j A^−(j+1) B Φ⁽ʲ⁾, i.e.
/// W[:, k] = Σ_{j ≤ k} M_j[:, k − j] with M_j = −A^−(j+1) B (A is triangular with the
/// negative diagonal −k/d, so invertible).
// NOLINTBEGIN(bugprone-easily-swappable-parameters): A, B of the realisation ẋ = A x + B u
Eigen::MatrixXd particular_solution(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B,
                                    int orders) {
  // NOLINTEND(bugprone-easily-swappable-parameters)
  Eigen::MatrixXd W = Eigen::MatrixXd::Zero(A.rows(), orders);
  if (A.rows() > 0) {
    const Eigen::MatrixXd A_inv = A.inverse();
    Eigen::MatrixXd M = -A_inv * B;
    for (int j = 0; j < orders; ++j) {
      W.rightCols(orders - j) += M.leftCols(orders - j);
      M = A_inv * M;
    }
  }
  return W;
}

/// Taylor coefficients at each interval's start, from the analytic derivatives at its
/// midpoint (exact: Φ is a polynomial of degree ≤ n − k there).
std::vector<Eigen::VectorXd> taylor_coefficients(const Trajectory& trajectory,
                                                 const std::vector<double>& breaks, int orders) {
  const std::size_t N = breaks.size() - 1;
  std::vector<double> at(static_cast<std::size_t>(orders));
  std::vector<Eigen::VectorXd> taylor(N, Eigen::VectorXd::Zero(orders));
  for (std::size_t i = 0; i < N; ++i) {
    const double h = 0.5 * (breaks[i + 1] - breaks[i]);
    trajectory.evaluate(breaks[i] + h, at);
    for (int k = 0; k < orders; ++k) {
      double sum = 0.0;
      double term = 1.0;
      for (int j = 0; k + j < orders; ++j) {
        sum += at[static_cast<std::size_t>(k) + static_cast<std::size_t>(j)] * term;
        term *= -h / (j + 1);
      }
      taylor[i](k) = sum;
    }
  }
  return taylor;
}

}  // namespace

constexpr frfkit::EnumNames<FeedforwardKind, 3> kFeedforwardNames{
    {{{FeedforwardKind::none, "none"},
      {FeedforwardKind::exact, "exact"},
      {FeedforwardKind::thesis, "thesis"}}}};

std::string_view to_string(FeedforwardKind k) { return kFeedforwardNames.name(k); }

std::optional<FeedforwardKind> feedforward_kind_from_string(std::string_view name) {
  return kFeedforwardNames.value(name);
}

void FeedforwardOptions::validate() const {
  if (!(std::isfinite(omega_c) && omega_c > 0.0)) {
    throw frf::InputError("", 0, "omega_c",
                          "must be positive and finite, got " + frf::format_double(omega_c));
  }
  const CompensationRelation& r = compensation;
  if (!(std::isfinite(r.angle_slope) && std::isfinite(r.angle_offset) &&
        std::isfinite(r.speed_slope))) {
    throw frf::InputError("", 0, "compensation", "the relation must be finite");
  }
  if (kind == FeedforwardKind::none && !r.identity()) {
    throw frf::InputError("", 0, "compensation", "needs an inverse model (feedforward none)");
  }
}

Feedforward::Feedforward(const Trajectory& trajectory, const InverseModel& model,
                         const FeedforwardOptions& options)
    : options_(options), q0_(trajectory.options().q0), q1_(trajectory.options().q1) {
  options_.validate();
  if (options_.kind != FeedforwardKind::none) match::validate(model);
  const Realisation re = realise(model, options_);
  const int n = static_cast<int>(trajectory.windows().size());
  check_smoothness(re, n);
  orders_ = n + 1;

  const auto m = static_cast<Eigen::Index>(re.cascade.rows().size());
  A_.setZero(m, m);
  Eigen::MatrixXd B = Eigen::MatrixXd::Zero(m, orders_);
  for (Eigen::Index i = 0; i < m; ++i) {
    const Form& row = re.cascade.rows()[static_cast<std::size_t>(i)];
    for (std::size_t j = 0; j < row.z.size(); ++j) A_(i, static_cast<Eigen::Index>(j)) = row.z[j];
    for (int k = 0; k < orders_; ++k) B(i, k) = row.phi[static_cast<std::size_t>(k)];
  }
  C_.setZero(kOutputs, m);
  E_.setZero(kOutputs, orders_);
  for (int r = 0; r < kOutputs; ++r) {
    const Form& f = re.outputs[static_cast<std::size_t>(r)];
    for (std::size_t j = 0; j < f.z.size(); ++j) C_(r, static_cast<Eigen::Index>(j)) = f.z[j];
    for (int k = 0; k < orders_; ++k) E_(r, k) = f.phi[static_cast<std::size_t>(k)];
    constant_(r) = f.constant;
  }
  W_ = particular_solution(A_, B, orders_);
  breaks_ = breakpoints(trajectory);
  taylor_ = taylor_coefficients(trajectory, breaks_, orders_);
  homogeneous_solutions();
}

void Feedforward::homogeneous_solutions() {
  // z is continuous: h_0 = −W Φ(0⁺) (z(0) = 0), then h_{i+1} = z(b_{i+1}) − W Φ(b_{i+1}⁺).
  const std::size_t N = breaks_.size() - 1;
  homogeneous_.assign(N + 1, Eigen::VectorXd::Zero(A_.rows()));
  Eigen::VectorXd phi(orders_);
  derivatives(0, 0.0, phi);
  homogeneous_[0] = -W_ * phi;
  for (std::size_t i = 0; i < N; ++i) {
    derivatives(static_cast<int>(i), breaks_[i + 1], phi);
    Eigen::VectorXd z = W_ * phi;
    if (A_.rows() > 0) z += (A_ * (breaks_[i + 1] - breaks_[i])).exp() * homogeneous_[i];
    derivatives(static_cast<int>(i + 1), breaks_[i + 1], phi);
    homogeneous_[i + 1] = z - W_ * phi;
  }
}

int Feedforward::interval(double t) const {
  if (t < 0.0) return -1;
  const auto N = static_cast<int>(breaks_.size()) - 1;
  if (t >= breaks_.back()) return N;
  const auto it = std::upper_bound(breaks_.begin(), breaks_.end(), t);
  return std::min(static_cast<int>(it - breaks_.begin()) - 1, N - 1);
}

void Feedforward::derivatives(int i, double t, Eigen::VectorXd& phi) const {
  phi.setZero(orders_);
  const auto N = static_cast<int>(breaks_.size()) - 1;
  if (i < 0 || i >= N) {
    phi(0) = i < 0 ? q0_ : q1_;
    return;
  }
  const Eigen::VectorXd& P = taylor_[static_cast<std::size_t>(i)];
  const double tau = t - breaks_[static_cast<std::size_t>(i)];
  for (int k = 0; k < orders_; ++k) {
    double sum = 0.0;  // Σ_j P[k + j] τʲ / j!, by Horner
    for (int j = orders_ - 1 - k; j >= 0; --j) sum = sum * tau / (j + 1) + P(k + j);
    phi(k) = sum;
  }
}

MotorReference Feedforward::output(const Eigen::VectorXd& z, const Eigen::VectorXd& phi) const {
  const Eigen::Matrix<double, kOutputs, 1> y = C_ * z + E_ * phi + constant_;
  return {y(0), y(1), y(2), y(3), y(4), y(5)};
}

MotorReference Feedforward::evaluate(double t) const {
  const int i = interval(t);
  Eigen::VectorXd phi(orders_);
  derivatives(i, t, phi);
  Eigen::VectorXd z = Eigen::VectorXd::Zero(A_.rows());
  if (i >= 0 && A_.rows() > 0) {
    const double tau = t - breaks_[static_cast<std::size_t>(i)];
    z = W_ * phi + (A_ * tau).exp() * homogeneous_[static_cast<std::size_t>(i)];
  }
  return output(z, phi);
}

void Feedforward::sample(double t0, double period, std::span<MotorReference> out) const {
  if (!(std::isfinite(t0) && std::isfinite(period) && period > 0.0)) {
    throw std::invalid_argument("Feedforward::sample: t0 must be finite and period positive");
  }
  const Eigen::Index m = A_.rows();
  const Eigen::MatrixXd step = m > 0 ? Eigen::MatrixXd((A_ * period).exp()) : Eigen::MatrixXd();
  Eigen::VectorXd phi(orders_);
  Eigen::VectorXd hom = Eigen::VectorXd::Zero(m);  // e^{A(t − b_i)} h_i
  Eigen::VectorXd z(m);
  int last = -2;
  for (std::size_t k = 0; k < out.size(); ++k) {
    const double t = t0 + static_cast<double>(k) * period;
    const int i = interval(t);
    derivatives(i, t, phi);
    if (i < 0 || m == 0) {
      hom.setZero();
    } else if (i == last) {
      hom = step * hom;  // same interval: advance the exponential by one period
    } else {
      const double tau = t - breaks_[static_cast<std::size_t>(i)];
      hom = (A_ * tau).exp() * homogeneous_[static_cast<std::size_t>(i)];
    }
    last = i;
    z.noalias() = W_ * phi;
    if (i >= 0) z += hom;
    out[k] = output(z, phi);
  }
}

}  // namespace match::ffw
