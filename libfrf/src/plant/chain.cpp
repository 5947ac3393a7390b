// SPDX-License-Identifier: GPL-3.0-or-later
#include "frf/chain.hpp"

#include <cmath>
#include <numeric>
#include <string>

#include "frf/error.hpp"

namespace frf {

double Chain::total_inertia() const {
  return std::accumulate(inertias.begin(), inertias.end(), 0.0);
}

void Chain::check() const {
  const auto fail = [](const std::string& reason) { throw InputError("", 0, "chain", reason); };
  if (inertias.size() < 2) {
    fail("needs at least two inertias, got " + std::to_string(inertias.size()));
  }
  if (stiffnesses.size() + 1 != inertias.size() || dampings.size() != stiffnesses.size()) {
    fail("needs one spring and one damper between neighbours, got " +
         std::to_string(inertias.size()) + " inertias, " + std::to_string(stiffnesses.size()) +
         " springs and " + std::to_string(dampings.size()) + " dampers");
  }
  // J_0 … J_n, k_1 … k_n, d_1 … d_n, as in the struct.
  const auto check_each = [&](const std::vector<double>& values, const char* name,
                              std::size_t first, bool zero_ok) {
    for (std::size_t i = 0; i < values.size(); ++i) {
      const double v = values[i];
      if (std::isfinite(v) && (v > 0.0 || (zero_ok && v == 0.0))) continue;
      fail(std::string(name) + std::to_string(first + i) + " must be " +
           (zero_ok ? ">= 0" : "> 0") + ", got " + format_double(v));
    }
  };
  check_each(inertias, "inertia J_", 0, false);
  check_each(stiffnesses, "stiffness k_", 1, false);
  check_each(dampings, "damping d_", 1, true);
}

Chain two_mass_chain(const TwoMassChainParams& p) {
  Chain c{{p.J_m, p.J_g}, {p.k_g}, {p.d_g}};
  c.check();
  return c;
}

Chain three_mass_chain(const ThreeMassChainParams& p) {
  Chain c{{p.J_m, p.J_g, p.J_l}, {p.k_g, p.k_l}, {p.d_g, p.d_l}};
  c.check();
  return c;
}

Chain lumped_link_chain(const LumpedLink& link) {
  if (link.elements < 1) {
    throw InputError("", 0, "elements", "must be >= 1, got " + std::to_string(link.elements));
  }
  if (!(link.J_tip >= 0.0)) {
    throw InputError("", 0, "J_tip", "must be >= 0, got " + format_double(link.J_tip));
  }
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
