// SPDX-License-Identifier: GPL-3.0-or-later
#include "frf/chain.hpp"

#include <cmath>
#include <numeric>
#include <stdexcept>
#include <string>

namespace frf {

double Chain::total_inertia() const {
  return std::accumulate(inertias.begin(), inertias.end(), 0.0);
}

void Chain::check() const {
  if (inertias.size() < 2) throw std::invalid_argument("Chain: needs at least two inertias");
  if (stiffnesses.size() + 1 != inertias.size() || dampings.size() != stiffnesses.size()) {
    throw std::invalid_argument("Chain: needs one spring and one damper between neighbours");
  }
  for (const double J : inertias) {
    if (!(J > 0.0) || !std::isfinite(J)) throw std::invalid_argument("Chain: inertia must be > 0");
  }
  for (const double k : stiffnesses) {
    if (!(k > 0.0) || !std::isfinite(k))
      throw std::invalid_argument("Chain: stiffness must be > 0");
  }
  for (const double d : dampings) {
    if (!(d >= 0.0) || !std::isfinite(d))
      throw std::invalid_argument("Chain: damping must be >= 0");
  }
}

Chain two_mass_chain(double J_m, double J_g, double k_g, double d_g) {
  Chain c{{J_m, J_g}, {k_g}, {d_g}};
  c.check();
  return c;
}

Chain three_mass_chain(double J_m, double J_g, double J_l, double k_g, double k_l, double d_g,
                       double d_l) {
  Chain c{{J_m, J_g, J_l}, {k_g, k_l}, {d_g, d_l}};
  c.check();
  return c;
}

Chain lumped_link_chain(const LumpedLink& link) {
  if (link.elements < 1) throw std::invalid_argument("LumpedLink: elements must be >= 1");
  if (!(link.J_tip >= 0.0)) throw std::invalid_argument("LumpedLink: J_tip must be >= 0");
  const int n = link.elements;
  // docs/MATH.md §4: element i has inertia J_l i²/Σj² (point masses at radius iL/n_e), and
  // n_e springs of n_e k_l (and dampers n_e d_l) in series give the link's k_l (d_l).
  double sum_sq = 0.0;
  for (int j = 1; j <= n; ++j) sum_sq += static_cast<double>(j) * j;
  Chain c;
  c.inertias = {link.J_m, link.J_g};
  c.stiffnesses = {link.k_g};
  c.dampings = {link.d_g};
  for (int i = 1; i <= n; ++i) {
    c.inertias.push_back(link.J_l * static_cast<double>(i) * i / sum_sq);
    c.stiffnesses.push_back(n * link.k_l);
    c.dampings.push_back(n * link.d_l);
  }
  c.inertias.back() += link.J_tip;
  c.check();
  return c;
}

StateSpace physical_state_space(const Chain& chain) {
  chain.check();
  const auto N = static_cast<Eigen::Index>(chain.inertias.size());
  Eigen::MatrixXd K = Eigen::MatrixXd::Zero(N, N);
  Eigen::MatrixXd D = Eigen::MatrixXd::Zero(N, N);
  for (Eigen::Index i = 1; i < N; ++i) {
    const double k = chain.stiffnesses[static_cast<std::size_t>(i - 1)];
    const double d = chain.dampings[static_cast<std::size_t>(i - 1)];
    K(i - 1, i - 1) += k;
    K(i, i) += k;
    K(i - 1, i) -= k;
    K(i, i - 1) -= k;
    D(i - 1, i - 1) += d;
    D(i, i) += d;
    D(i - 1, i) -= d;
    D(i, i - 1) -= d;
  }
  Eigen::VectorXd inv_J(N);
  for (Eigen::Index i = 0; i < N; ++i) inv_J(i) = 1.0 / chain.inertias[static_cast<std::size_t>(i)];

  StateSpace s;
  s.A = Eigen::MatrixXd::Zero(2 * N, 2 * N);
  s.A.topRightCorner(N, N).setIdentity();
  s.A.bottomLeftCorner(N, N) = -(inv_J.asDiagonal() * K);
  s.A.bottomRightCorner(N, N) = -(inv_J.asDiagonal() * D);
  s.B = Eigen::VectorXd::Zero(2 * N);
  s.B(N) = inv_J(0);
  s.C = Eigen::MatrixXd::Zero(4, 2 * N);
  s.C(0, 0) = 1.0;          // pos_m
  s.C(1, N) = 1.0;          // vel_m
  s.C.row(2) = s.A.row(N);  // acc_m
  s.C(3, N - 1) = 1.0;      // pos_l
  s.D = Eigen::VectorXd::Zero(4);
  s.D(2) = inv_J(0);
  return s;
}

StateSpace decoupled_state_space(const Chain& chain) {
  chain.check();
  const auto N = static_cast<Eigen::Index>(chain.inertias.size());
  const Eigen::Index n = N - 1;  // springs
  const double J_tot = chain.total_inertia();
  auto J = [&](Eigen::Index i) { return chain.inertias[static_cast<std::size_t>(i)]; };
  auto k = [&](Eigen::Index j) { return chain.stiffnesses[static_cast<std::size_t>(j)]; };
  auto d = [&](Eigen::Index j) { return chain.dampings[static_cast<std::size_t>(j)]; };

  // States [r, δ_1…δ_n, ṙ, δ̇_1…δ̇_n]. With S the difference operator (δ = Sφ) and
  // L = S M⁻¹ Sᵀ (tridiagonal), δ̈ = −L diag(k) δ − L diag(d) δ̇ + S M⁻¹ e_0 u and J_tot r̈ = u.
  StateSpace s;
  s.A = Eigen::MatrixXd::Zero(2 * N, 2 * N);
  s.A(0, N) = 1.0;
  for (Eigen::Index a = 0; a < n; ++a) {
    s.A(1 + a, N + 1 + a) = 1.0;
    for (Eigen::Index b = std::max<Eigen::Index>(0, a - 1); b <= std::min(n - 1, a + 1); ++b) {
      double L = 0.0;  // (S M⁻¹ Sᵀ)_ab, spring a joins inertias a and a+1
      if (b == a) L = 1.0 / J(a) + 1.0 / J(a + 1);
      if (b == a + 1) L = -1.0 / J(a + 1);
      if (b == a - 1) L = -1.0 / J(a);
      s.A(N + 1 + a, 1 + b) = -L * k(b);
      s.A(N + 1 + a, N + 1 + b) = -L * d(b);
    }
  }
  s.B = Eigen::VectorXd::Zero(2 * N);
  s.B(N) = 1.0 / J_tot;
  s.B(N + 1) = 1.0 / J(0);

  // φ_i = r + Σ_j (w_j − [j ≤ i]) δ_j with w_j = Σ_{i ≥ j} J_i / J_tot.
  Eigen::VectorXd w(n);
  double tail = 0.0;
  for (Eigen::Index j = n; j >= 1; --j) {
    tail += J(j);
    w(j - 1) = tail / J_tot;
  }
  s.C = Eigen::MatrixXd::Zero(4, 2 * N);
  s.C(0, 0) = 1.0;  // pos_m
  s.C.row(0).segment(1, n) = w.transpose();
  s.C(1, N) = 1.0;  // vel_m
  s.C.row(1).segment(N + 1, n) = w.transpose();
  s.C(2, 1) = -k(0) / J(0);  // acc_m = (u − k_1 δ_1 − d_1 δ̇_1) / J_0
  s.C(2, N + 1) = -d(0) / J(0);
  s.C(3, 0) = 1.0;  // pos_l, the last inertia
  s.C.row(3).segment(1, n) = (w.array() - 1.0).matrix().transpose();
  s.D = Eigen::VectorXd::Zero(4);
  s.D(2) = 1.0 / J(0);
  return s;
}

}  // namespace frf
