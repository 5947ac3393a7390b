// SPDX-License-Identifier: GPL-3.0-or-later
#include "features/product_model.hpp"

#include <cmath>
#include <cstddef>
#include <vector>

#include <Eigen/Cholesky>

namespace frf::detail {
namespace {

// Levenberg–Marquardt: λ starts at kLambdaStart, is divided by kLambdaFactor after an accepted
// step (not below kLambdaMin) and multiplied by it after a rejected one; no step is found once
// λ reaches kLambdaMax. kScaleFloor keeps Marquardt's diagonal scaling positive for a parameter
// the lines do not see; kConverged is the relative cost gain and the step size (in θ) below
// which the fit has converged.
constexpr int kMaxIterations = 200;
constexpr double kLambdaStart = 1e-3;
constexpr double kLambdaMin = 1e-15;
constexpr double kLambdaMax = 1e16;
constexpr double kLambdaFactor = 4.0;
constexpr double kScaleFloor = 1e-24;
constexpr double kConverged = 1e-12;
// A fit that crawls (a flat valley, two sections cancelling) has stalled once kStallWindow
// accepted steps have lowered the cost by less than kStalled of it, together.
constexpr int kStallWindow = 10;
constexpr double kStalled = 1e-5;

/// A section of the model: ω_n, ζ, whether it is a zero, and its θ index (log ω_n; ζ next).
struct SectionAt {
  double omega_n;
  double zeta;
  bool is_zero;
  Eigen::Index col;
};

/// q = s²/ω_n² + 2ζ s/ω_n + 1 at s = jω, as re + j im, and the derivatives of log q by log ω_n and
/// by ζ: ∂q/∂log ω_n = 2x² − 2jζx and ∂q/∂ζ = 2jx (x = ω/ω_n), each over q.
struct SectionValue {
  double re;
  double im;
  double d_log_omega_re = 0.0;
  double d_log_omega_im = 0.0;
  double d_zeta_re = 0.0;
  double d_zeta_im = 0.0;
};

SectionValue section_value(double x, double zeta, bool derivatives) {
  SectionValue v{1.0 - x * x, 2.0 * zeta * x};
  if (!derivatives) return v;
  const double inv_norm = 1.0 / (v.re * v.re + v.im * v.im);
  const double c = 2.0 * x * x;  // ∂q/∂log ω_n = c + j d
  const double d = -v.im;
  v.d_log_omega_re = (c * v.re + d * v.im) * inv_norm;
  v.d_log_omega_im = (d * v.re - c * v.im) * inv_norm;
  v.d_zeta_re = 2.0 * x * v.im * inv_norm;  // ∂q/∂ζ = 2jx
  v.d_zeta_im = 2.0 * x * v.re * inv_norm;
  return v;
}

/// (a + jb) *= (c + jd).
void multiply(double& a, double& b, double c, double d) {
  const double re = a * c - b * d;
  b = a * d + b * c;
  a = re;
}

/// The model's sections in θ order: pair p's zero then its pole, then the unpaired ones.
std::vector<SectionAt> sections_of(const Model& m) {
  std::vector<SectionAt> out;
  out.reserve(static_cast<std::size_t>(m.n_z) + static_cast<std::size_t>(m.n_p));
  for (int p = 0; p < m.paired(); ++p) {
    out.push_back({m.omega_z(p), m.zeta_z(p), true, m.zero_index(p)});
    out.push_back({m.omega_p(p), m.zeta_p(p), false, m.pole_index(p)});
  }
  for (int i = m.paired(); i < m.n_z; ++i) {
    out.push_back({m.omega_z(i), m.zeta_z(i), true, m.zero_index(i)});
  }
  for (int i = m.paired(); i < m.n_p; ++i) {
    out.push_back({m.omega_p(i), m.zeta_p(i), false, m.pole_index(i)});
  }
  return out;
}

/// Multiplies line i's real zeros into `zeros`, with their Jacobian columns.
void real_zeros(const Model& m, const Line& l, Eigen::Index i, Eigen::Index k, Complex& zeros,
                Jacobian* jac) {
  for (int r = 0; r < m.n_r; ++r) {
    const Complex q(1.0, l.omega * m.tau(r));
    zeros *= q;
    if (jac != nullptr) {
      const Complex d_tau = Complex(0.0, l.omega) * std::conj(q) / std::norm(q);
      (*jac)(i, m.real_index(r)) = l.sqrt_weight * d_tau.real();
      (*jac)(i + k, m.real_index(r)) = l.sqrt_weight * d_tau.imag();
    }
  }
}

void clamp_bounds(Model& m) {
  for (int i = 0; i < m.n_z; ++i) {
    m.theta(m.zero_index(i) + 1) = std::clamp(m.theta(m.zero_index(i) + 1), kZetaMin, kZetaMax);
  }
  for (int i = 0; i < m.n_p; ++i) {
    m.theta(m.pole_index(i) + 1) = std::clamp(m.theta(m.pole_index(i) + 1), kZetaMin, kZetaMax);
  }
  for (int r = 0; r < m.n_r; ++r)
    m.theta(m.real_index(r)) = std::max(m.theta(m.real_index(r)), 0.0);
}

/// Fixes, for the step, each parameter that sits on its bound with the gradient pushing it
/// further out (the active set of the bounds ζ ∈ [kZetaMin, kZetaMax], τ ≥ 0): its row and column
/// of the damped normal equations become the identity and its gradient 0, so the step leaves it
/// where it is and moves the others as the constrained problem wants. Without this the clamped
/// step is poor, λ grows, and the fit crawls along the bound for hundreds of iterations.
void hold_active_bounds(const Model& m, Eigen::MatrixXd& damped, Eigen::VectorXd& gradient) {
  const auto hold = [&](Eigen::Index j) {
    damped.row(j).setZero();
    damped.col(j).setZero();
    damped(j, j) = 1.0;
    gradient(j) = 0.0;
  };
  const auto zeta = [&](Eigen::Index j) {
    const double z = m.theta(j);
    if ((z <= kZetaMin && gradient(j) > 0.0) || (z >= kZetaMax && gradient(j) < 0.0)) hold(j);
  };
  for (int i = 0; i < m.n_z; ++i) zeta(m.zero_index(i) + 1);
  for (int i = 0; i < m.n_p; ++i) zeta(m.pole_index(i) + 1);
  for (int r = 0; r < m.n_r; ++r) {
    if (m.tau(r) <= 0.0 && gradient(m.real_index(r)) > 0.0) hold(m.real_index(r));
  }
}

}  // namespace

Model make_model(double log_j_tot, const Sections& zeros, const Sections& poles,
                 const std::vector<double>& taus) {
  Model m;
  m.n_z = static_cast<int>(zeros.size());
  m.n_p = static_cast<int>(poles.size());
  m.n_r = static_cast<int>(taus.size());
  m.theta = Eigen::VectorXd::Zero(1 + 2 * (m.n_z + m.n_p) + m.n_r);
  m.theta(0) = log_j_tot;
  for (int i = 0; i < m.n_z; ++i) {
    m.theta(m.zero_index(i)) = std::log(zeros[static_cast<std::size_t>(i)].first);
    m.theta(m.zero_index(i) + 1) = zeros[static_cast<std::size_t>(i)].second;
  }
  for (int i = 0; i < m.n_p; ++i) {
    m.theta(m.pole_index(i)) = std::log(poles[static_cast<std::size_t>(i)].first);
    m.theta(m.pole_index(i) + 1) = poles[static_cast<std::size_t>(i)].second;
  }
  for (int r = 0; r < m.n_r; ++r) m.theta(m.real_index(r)) = taus[static_cast<std::size_t>(r)];
  return m;
}

/// G_θ = Z/(J_tot P) with Z, P the products of the zero and pole factors, so each line takes
/// one log, ½ ln(|Z|²/|P|²), and one atan2, arg(Z P̄ conj(Ĝ)): the sum of the sections'
/// arguments modulo 2π, which the wrap needs anyway. Z and P stay far inside double range:
/// |q| ≤ (ω/ω_n)² per section, ≤ 20 sections. Real arithmetic and a row-major Jacobian: this is
/// where the features spend their time.
void residuals(const Model& m, const std::vector<Line>& lines, Eigen::VectorXd& r, Jacobian* jac) {
  const auto k = static_cast<Eigen::Index>(lines.size());
  r.resize(2 * k);
  if (jac != nullptr) jac->resize(2 * k, m.theta.size());
  const std::vector<SectionAt> sections = sections_of(m);
  std::vector<double> inv_omega_n;
  inv_omega_n.reserve(sections.size());
  for (const SectionAt& s : sections) inv_omega_n.push_back(1.0 / s.omega_n);
  for (Eigen::Index i = 0; i < k; ++i) {
    const Line& l = lines[static_cast<std::size_t>(i)];
    const double sw = l.sqrt_weight;
    double z_re = 1.0;
    double z_im = 0.0;
    double p_re = 1.0;
    double p_im = 0.0;
    for (std::size_t j = 0; j < sections.size(); ++j) {
      const SectionAt& s = sections[j];
      const SectionValue q = section_value(l.omega * inv_omega_n[j], s.zeta, jac != nullptr);
      if (s.is_zero) {
        multiply(z_re, z_im, q.re, q.im);
      } else {
        multiply(p_re, p_im, q.re, q.im);
      }
      if (jac != nullptr) {
        const double f = s.is_zero ? sw : -sw;
        (*jac)(i, s.col) = f * q.d_log_omega_re;
        (*jac)(i + k, s.col) = f * q.d_log_omega_im;
        (*jac)(i, s.col + 1) = f * q.d_zeta_re;
        (*jac)(i + k, s.col + 1) = f * q.d_zeta_im;
      }
    }
    Complex zeros(z_re, z_im);
    real_zeros(m, l, i, k, zeros, jac);
    const Complex poles(p_re, p_im);
    const Complex phase = zeros * std::conj(poles) * std::conj(l.g);
    r(i) = sw * (0.5 * std::log(std::norm(zeros) / std::norm(poles)) - m.theta(0) - l.log_g.real());
    r(i + k) = sw * std::atan2(phase.imag(), phase.real());
    if (jac != nullptr) {
      (*jac)(i, 0) = -sw;
      (*jac)(i + k, 0) = 0.0;
    }
  }
}

/// Marquardt's diagonal scaling, each step from the damped normal equations (at most 41
/// parameters).
std::pair<double, int> levenberg_marquardt(Model& m, const std::vector<Line>& lines,
                                           const GiveUp& give_up) {
  Eigen::VectorXd r;
  Jacobian jac;
  residuals(m, lines, r, &jac);
  double cost = r.squaredNorm();
  double lambda = kLambdaStart;
  std::vector<double> costs{cost};  // after each accepted step
  int iter = 0;
  for (; iter < kMaxIterations; ++iter) {
    Eigen::MatrixXd normal = Eigen::MatrixXd::Zero(jac.cols(), jac.cols());
    normal.selfadjointView<Eigen::Lower>().rankUpdate(jac.transpose());
    normal.triangularView<Eigen::StrictlyUpper>() = normal.transpose();
    const Eigen::VectorXd gradient = jac.transpose() * r;
    const Eigen::VectorXd scale = normal.diagonal().cwiseMax(kScaleFloor);
    bool accepted = false;
    Eigen::VectorXd step;
    while (lambda < kLambdaMax) {
      Eigen::MatrixXd damped = normal;
      damped.diagonal() += lambda * scale;
      Eigen::VectorXd free_gradient = gradient;
      hold_active_bounds(m, damped, free_gradient);
      step = -damped.ldlt().solve(free_gradient);
      Model trial{m.theta + step, m.n_z, m.n_p, m.n_r};
      clamp_bounds(trial);
      Eigen::VectorXd r_trial;
      residuals(trial, lines, r_trial, nullptr);
      const double c = r_trial.squaredNorm();
      if (std::isfinite(c) && c <= cost) {
        step = trial.theta - m.theta;
        m = std::move(trial);
        const double gain = cost - c;
        cost = c;
        lambda = std::max(lambda / kLambdaFactor, kLambdaMin);
        accepted = true;
        // Converged: the step is negligible, or the cost no longer falls (a noisy minimum).
        costs.push_back(cost);
        const bool stalled = costs.size() > kStallWindow &&
                             costs[costs.size() - 1 - kStallWindow] - cost <= kStalled * cost;
        if (gain <= kConverged * (cost + gain) || step.lpNorm<Eigen::Infinity>() < kConverged ||
            stalled || (give_up && give_up(m))) {
          return {cost, iter + 1};
        }
        break;
      }
      lambda *= kLambdaFactor;
    }
    if (!accepted) break;
    residuals(m, lines, r, &jac);
  }
  return {cost, iter};
}

}  // namespace frf::detail
