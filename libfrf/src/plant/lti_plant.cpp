// SPDX-License-Identifier: GPL-3.0-or-later
#include "frf/lti_plant.hpp"

#include <cmath>
#include <complex>
#include <numeric>
#include <optional>
#include <stdexcept>
#include <string>

#include <Eigen/Eigenvalues>
#include <Eigen/LU>
#include <Eigen/SVD>

namespace frf {
namespace {

using Complex = std::complex<double>;

// Eigenvector matrices worse conditioned than this are treated as defective.
constexpr double kMaxEigenvectorCondition = 1e8;

// φ1 and φ2 by their series for |x| ≤ kSeriesRadius, where the closed forms cancel: kSeriesTerms
// terms leave a remainder below 0.5^30 / 30! ≈ 4e-42 of the sum.
constexpr double kSeriesRadius = 0.5;
constexpr int kSeriesTerms = 30;

// φ1(x) = (e^x − 1)/x and φ2(x) = (e^x − 1 − x)/x² (docs/MATH.md §6), by their series near 0.
Complex phi1(Complex x) {
  if (std::abs(x) > kSeriesRadius) return (std::exp(x) - 1.0) / x;
  Complex term = 1.0, sum = 1.0;
  for (int k = 1; k < kSeriesTerms; ++k) {
    term *= x / static_cast<double>(k + 1);
    sum += term;
  }
  return sum;
}

Complex phi2(Complex x) {
  if (std::abs(x) > kSeriesRadius) return (std::exp(x) - 1.0 - x) / (x * x);
  Complex term = 0.5, sum = 0.5;
  for (int k = 1; k < kSeriesTerms; ++k) {
    term *= x / static_cast<double>(k + 2);
    sum += term;
  }
  return sum;
}

// The sets of states that A couples (connected components of its sparsity graph).
std::vector<std::vector<Eigen::Index>> coupled_blocks(const Eigen::MatrixXd& A) {
  const Eigen::Index n = A.rows();
  std::vector<Eigen::Index> parent(static_cast<std::size_t>(n));
  std::iota(parent.begin(), parent.end(), Eigen::Index{0});
  auto find = [&](Eigen::Index i) {
    while (parent[static_cast<std::size_t>(i)] != i) {
      parent[static_cast<std::size_t>(i)] =
          parent[static_cast<std::size_t>(parent[static_cast<std::size_t>(i)])];
      i = parent[static_cast<std::size_t>(i)];
    }
    return i;
  };
  for (Eigen::Index i = 0; i < n; ++i) {
    for (Eigen::Index j = 0; j < n; ++j) {
      if (A(i, j) != 0.0) parent[static_cast<std::size_t>(find(i))] = find(j);
    }
  }
  std::vector<std::vector<Eigen::Index>> blocks;
  std::vector<Eigen::Index> block_of(static_cast<std::size_t>(n), -1);
  for (Eigen::Index i = 0; i < n; ++i) {
    const Eigen::Index root = find(i);
    auto& b = block_of[static_cast<std::size_t>(root)];
    if (b < 0) {
      b = static_cast<Eigen::Index>(blocks.size());
      blocks.emplace_back();
    }
    blocks[static_cast<std::size_t>(b)].push_back(i);
  }
  return blocks;
}

StateSpace sub_system(const StateSpace& sys, const std::vector<Eigen::Index>& idx) {
  const auto m = static_cast<Eigen::Index>(idx.size());
  StateSpace s;
  s.A.resize(m, m);
  s.B.resize(m);
  s.C.resize(sys.outputs(), m);
  for (Eigen::Index a = 0; a < m; ++a) {
    const Eigen::Index i = idx[static_cast<std::size_t>(a)];
    s.B(a) = sys.B(i);
    s.C.col(a) = sys.C.col(i);
    for (Eigen::Index b = 0; b < m; ++b) s.A(a, b) = sys.A(i, idx[static_cast<std::size_t>(b)]);
  }
  s.D = sys.D;
  return s;
}

/// A block in modal form: its eigenvalues λ, and B and C in eigenvector coordinates
/// (b = V⁻¹ B, c = C V).
struct ModalForm {
  Eigen::VectorXcd lambda;
  Eigen::VectorXcd b;
  Eigen::MatrixXcd c;
};

/// The block balanced and diagonalised; nullopt when Eigen fails or the eigenvectors are worse
/// conditioned than kMaxEigenvectorCondition (a defective eigenvalue: realise it densely).
std::optional<ModalForm> modal_form(StateSpace s) {
  // Balance: x = D x̃, so Ã = D⁻¹ A D, B̃ = D⁻¹ B, C̃ = C D.
  const Eigen::VectorXd bal = balancing_scales(s.A);
  s.A = bal.cwiseInverse().asDiagonal() * s.A * bal.asDiagonal();
  s.B = s.B.cwiseQuotient(bal);
  s.C = s.C * bal.asDiagonal();
  const Eigen::EigenSolver<Eigen::MatrixXd> es(s.A, true);
  if (es.info() != Eigen::Success) return std::nullopt;
  const Eigen::MatrixXcd V = es.eigenvectors();
  const Eigen::JacobiSVD<Eigen::MatrixXcd> svd(V);
  const auto& sv = svd.singularValues();
  if (!(sv(sv.size() - 1) > 0.0 && sv(0) / sv(sv.size() - 1) < kMaxEigenvectorCondition)) {
    return std::nullopt;
  }
  const Eigen::PartialPivLU<Eigen::MatrixXcd> lu(V);
  return ModalForm{es.eigenvalues(), lu.solve(s.B.cast<Complex>()), s.C.cast<Complex>() * V};
}

/// One mode sampled with period T (docs/MATH.md §6): z_k = λ_d z_{k−1} + h0 u_{k−1} + h1 u_k.
struct SampledMode {
  Complex lambda_d;
  Complex h0;
  Complex h1;
};

// NOLINTBEGIN(bugprone-easily-swappable-parameters): the mode's eigenvalue λ, then its input b
SampledMode sample_mode(Complex lambda, Complex b, double T, bool foh) {
  // NOLINTEND(bugprone-easily-swappable-parameters)
  const Complex x = lambda * T;
  const Complex g0 = T * phi1(x) * b;
  const Complex g1 = foh ? T * phi2(x) * b : Complex(0.0);
  return {std::exp(x), g0 - g1, g1};
}

/// The dense block's Φ, h0 = Γ0 − Γ1, h1 = Γ1 and C, row-major, appended to the vectors.
// NOLINTBEGIN(bugprone-easily-swappable-parameters): Φ, h0, h1, C: the realisation's four row-major
// arrays, in its order
void flatten_dense(const DiscreteStateSpace& d, std::vector<double>& Phi, std::vector<double>& h0,
                   std::vector<double>& h1, std::vector<double>& C) {
  // NOLINTEND(bugprone-easily-swappable-parameters)
  const Eigen::Index n = d.Phi.rows();
  for (Eigen::Index i = 0; i < n; ++i) {
    for (Eigen::Index j = 0; j < n; ++j) Phi.push_back(d.Phi(i, j));
    h0.push_back(d.Gamma0(i) - d.Gamma1(i));
    h1.push_back(d.Gamma1(i));
  }
  for (Eigen::Index r = 0; r < d.C.rows(); ++r) {
    for (Eigen::Index j = 0; j < n; ++j) C.push_back(d.C(r, j));
  }
}

}  // namespace

LtiPlant::LtiPlant(const StateSpace& sys, std::span<const Signal> rows, const Options& options)
    : options_(options), signals_(rows.begin(), rows.end()) {
  sys.check_dimensions();
  if (!(options.sample_rate_hz > 0.0) || !std::isfinite(options.sample_rate_hz)) {
    throw std::invalid_argument("LtiPlant: sample_rate_hz must be positive");
  }
  if (static_cast<Eigen::Index>(rows.size()) != sys.outputs()) {
    throw std::invalid_argument("LtiPlant: one signal per output row is needed");
  }
  discrete_ = discretise(sys, 1.0 / options.sample_rate_hz, options.hold);
  D_.assign(sys.D.data(), sys.D.data() + sys.D.size());
  build_realisation(sys);
  reset();
}

void LtiPlant::build_realisation(const StateSpace& sys) {
  const double T = 1.0 / options_.sample_rate_hz;
  const bool foh = options_.hold == Hold::foh;
  const Eigen::Index p = sys.outputs();
  std::vector<Eigen::Index> dense_idx;
  std::vector<std::vector<Complex>> c_modes(static_cast<std::size_t>(p));

  const auto blocks =
      options_.modal ? coupled_blocks(sys.A) : std::vector<std::vector<Eigen::Index>>{};
  if (!options_.modal) {
    dense_idx.resize(static_cast<std::size_t>(sys.states()));
    std::iota(dense_idx.begin(), dense_idx.end(), Eigen::Index{0});
  }
  for (const auto& block : blocks) {
    const std::optional<ModalForm> form = modal_form(sub_system(sys, block));
    if (!form) {
      dense_idx.insert(dense_idx.end(), block.begin(), block.end());
      continue;
    }
    for (Eigen::Index i = 0; i < form->lambda.size(); ++i) {
      // Eigen returns each conjugate pair as exact conjugates; keep the upper one, twice.
      const Complex lambda = form->lambda(i);
      if (lambda.imag() < 0.0) continue;
      const double factor = lambda.imag() > 0.0 ? 2.0 : 1.0;
      const SampledMode mode = sample_mode(lambda, form->b(i), T, foh);
      modes_.lr.push_back(mode.lambda_d.real());
      modes_.li.push_back(mode.lambda_d.imag());
      modes_.h0r.push_back(mode.h0.real());
      modes_.h0i.push_back(mode.h0.imag());
      modes_.h1r.push_back(mode.h1.real());
      modes_.h1i.push_back(mode.h1.imag());
      for (Eigen::Index j = 0; j < p; ++j) {
        c_modes[static_cast<std::size_t>(j)].push_back(factor * form->c(j, i));
      }
    }
  }
  const std::size_t M = modes_.lr.size();
  modes_.zr.assign(M, 0.0);
  modes_.zi.assign(M, 0.0);
  for (const auto& row : c_modes) {
    for (const Complex& v : row) {
      modes_.cr.push_back(v.real());
      modes_.ci.push_back(v.imag());
    }
  }

  dense_.n = dense_idx.size();
  if (dense_.n > 0) {
    flatten_dense(discretise(sub_system(sys, dense_idx), T, options_.hold), dense_.Phi, dense_.h0,
                  dense_.h1, dense_.C);
  }
  dense_.x.assign(dense_.n, 0.0);
  dense_.x_next.assign(dense_.n, 0.0);
}

void LtiPlant::reset() {
  std::fill(modes_.zr.begin(), modes_.zr.end(), 0.0);
  std::fill(modes_.zi.begin(), modes_.zi.end(), 0.0);
  std::fill(dense_.x.begin(), dense_.x.end(), 0.0);
  u_prev_ = 0.0;
  started_ = false;
}

void LtiPlant::step(std::span<const double> tau, const OutputBlock& out) {
  // The rows asked for, at most one per signal.
  std::array<std::size_t, kAllSignals.size()> rows{};
  std::array<double*, kAllSignals.size()> dst{};
  std::size_t wanted = 0;
  for (const Signal s : kAllSignals) {
    const std::span<double> o = out.get(s);
    if (o.empty()) continue;
    if (o.size() != tau.size()) throw std::logic_error("LtiPlant::step: output size differs");
    std::size_t r = 0;
    while (r < signals_.size() && signals_[r] != s) ++r;
    if (r == signals_.size()) {
      throw std::logic_error("LtiPlant::step: plant has no output " + std::string(to_string(s)));
    }
    rows[wanted] = r;
    dst[wanted++] = o.data();
  }

  const std::size_t M = modes_.lr.size();
  const std::size_t nd = dense_.n;
  double* const zr = modes_.zr.data();
  double* const zi = modes_.zi.data();
  const double* const lr = modes_.lr.data();
  const double* const li = modes_.li.data();
  const double* const h0r = modes_.h0r.data();
  const double* const h0i = modes_.h0i.data();
  const double* const h1r = modes_.h1r.data();
  const double* const h1i = modes_.h1i.data();

  for (std::size_t k = 0; k < tau.size(); ++k) {
    const double u = tau[k];
    if (started_) {
      const double up = u_prev_;
      for (std::size_t m = 0; m < M; ++m) {
        const double r = lr[m] * zr[m] - li[m] * zi[m] + h0r[m] * up + h1r[m] * u;
        const double i = lr[m] * zi[m] + li[m] * zr[m] + h0i[m] * up + h1i[m] * u;
        zr[m] = r;
        zi[m] = i;
      }
      for (std::size_t a = 0; a < nd; ++a) {
        double v = dense_.h0[a] * up + dense_.h1[a] * u;
        for (std::size_t b = 0; b < nd; ++b) v += dense_.Phi[a * nd + b] * dense_.x[b];
        dense_.x_next[a] = v;
      }
      dense_.x.swap(dense_.x_next);
    }
    started_ = true;
    for (std::size_t w = 0; w < wanted; ++w) {
      const std::size_t r = rows[w];
      const double* const cr = modes_.cr.data() + r * M;
      const double* const ci = modes_.ci.data() + r * M;
      double y = D_[r] * u;
      for (std::size_t m = 0; m < M; ++m) y += cr[m] * zr[m] - ci[m] * zi[m];
      for (std::size_t b = 0; b < nd; ++b) y += dense_.C[r * nd + b] * dense_.x[b];
      dst[w][k] = y;
    }
    u_prev_ = u;
  }
}

}  // namespace frf
