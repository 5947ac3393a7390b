// SPDX-License-Identifier: GPL-3.0-or-later
#include "frf/beam_fem.hpp"

#include <array>
#include <cassert>
#include <cmath>
#include <stdexcept>
#include <string>

#include <Eigen/Eigenvalues>

namespace frf {
namespace {

using Eigen::Index;

void require(bool ok, const std::string& what) {
  if (!ok) throw std::invalid_argument("BeamFem: " + what);
}

// Link-side matrices over [θ, w_1, w′_1, …, w_n, w′_n] (docs/MATH.md §5).
struct LinkMatrices {
  Eigen::MatrixXd M, K;
};

LinkMatrices link_matrices(const BeamFem& b) {
  const int n = b.elements;
  const Index size = 1 + 2 * static_cast<Index>(n);
  const double L = b.length_m;
  const double h = L / n;
  const double rA = b.mass_per_length;
  // Hermite cubic element on [x_a, x_a + h], dofs (w_a, w′_a, w_b, w′_b): consistent mass
  // ρA h/420 [...], stiffness EI/h³ [...].
  const std::array<std::array<double, 4>, 4> me = {
      {{156.0, 22.0 * h, 54.0, -13.0 * h},
       {22.0 * h, 4.0 * h * h, 13.0 * h, -3.0 * h * h},
       {54.0, 13.0 * h, 156.0, -22.0 * h},
       {-13.0 * h, -3.0 * h * h, -22.0 * h, 4.0 * h * h}}};
  const std::array<std::array<double, 4>, 4> ke = {{{12.0, 6.0 * h, -12.0, 6.0 * h},
                                                    {6.0 * h, 4.0 * h * h, -6.0 * h, 2.0 * h * h},
                                                    {-12.0, -6.0 * h, 12.0, -6.0 * h},
                                                    {6.0 * h, 2.0 * h * h, -6.0 * h, 4.0 * h * h}}};
  const double m_scale = rA * h / 420.0;
  const double k_scale = b.EI / (h * h * h);

  LinkMatrices out{Eigen::MatrixXd::Zero(size, size), Eigen::MatrixXd::Zero(size, size)};
  Eigen::MatrixXd& M = out.M;
  M(0, 0) = b.J_hub + rA * L * L * L / 3.0 + b.tip_mass * L * L + b.tip_inertia;
  for (int e = 0; e < n; ++e) {
    const double xa = e * h;
    // The rigid-rotation coupling ∫ρA x N_i dx of the element's shape functions.
    const std::array<double, 4> ce = {
        rA * h * (xa / 2.0 + 3.0 * h / 20.0), rA * h * (xa * h / 12.0 + h * h / 30.0),
        rA * h * (xa / 2.0 + 7.0 * h / 20.0), rA * h * (-xa * h / 12.0 - h * h / 20.0)};
    // Global index of the element's dofs; node e's are −1 and 0 for the clamped root.
    const Index first = 2 * static_cast<Index>(e) - 1;
    for (Index a = 0; a < 4; ++a) {
      const Index ia = first + a;
      if (ia < 1) continue;
      const auto ua = static_cast<std::size_t>(a);
      M(0, ia) += ce[ua];
      M(ia, 0) += ce[ua];
      for (Index c = 0; c < 4; ++c) {
        const Index ic = first + c;
        if (ic < 1) continue;
        const auto uc = static_cast<std::size_t>(c);
        M(ia, ic) += m_scale * me[ua][uc];
        out.K(ia, ic) += k_scale * ke[ua][uc];
      }
    }
  }
  // Tip mass and rotary inertia: ½ m (Lθ̇ + ẇ_L)² + ½ I (θ̇ + ẇ′_L)².
  const Index w_tip = size - 2;
  const Index s_tip = size - 1;
  M(w_tip, w_tip) += b.tip_mass;
  M(s_tip, s_tip) += b.tip_inertia;
  M(0, w_tip) += b.tip_mass * L;
  M(w_tip, 0) += b.tip_mass * L;
  M(0, s_tip) += b.tip_inertia;
  M(s_tip, 0) += b.tip_inertia;
  return out;
}

// The bending damping on the deflection block (docs/MATH.md §5): modal, M V diag(2ζω) Vᵀ M with
// V the mass-normalised modes of the hub-locked beam, or Rayleigh α M + β K.
Eigen::MatrixXd beam_damping(const BeamFem& b, const Eigen::MatrixXd& Mw,
                             const Eigen::MatrixXd& Kw) {
  if (b.damping.type == BeamDamping::Type::rayleigh) {
    return b.damping.alpha * Mw + b.damping.beta * Kw;
  }
  const Eigen::GeneralizedSelfAdjointEigenSolver<Eigen::MatrixXd> es(Kw, Mw);
  assert(es.info() == Eigen::Success);
  const Eigen::VectorXd c = 2.0 * b.damping.zeta * es.eigenvalues().cwiseMax(0.0).cwiseSqrt();
  const Eigen::MatrixXd MV = Mw * es.eigenvectors();
  return MV * c.asDiagonal() * MV.transpose();
}

// Adds the spring or damper v between coordinates 0 (motor) and 1 (hub).
void add_gearbox(Eigen::MatrixXd& X, double v) {
  X(0, 0) += v;
  X(1, 1) += v;
  X(0, 1) -= v;
  X(1, 0) -= v;
}

}  // namespace

double BeamFem::total_inertia() const {
  const double L = length_m;
  return J_m + (J_hub + mass_per_length * L * L * L / 3.0 + tip_mass * L * L + tip_inertia) /
                   (gear_ratio * gear_ratio);
}

void BeamFem::check() const {
  const auto positive = [](double v) { return v > 0.0 && std::isfinite(v); };
  const auto non_negative = [](double v) { return v >= 0.0 && std::isfinite(v); };
  require(positive(J_m), "J_m must be > 0");
  require(positive(k_g), "k_g must be > 0");
  require(non_negative(d_g), "d_g must be >= 0");
  require(gear_ratio >= 1.0 && std::isfinite(gear_ratio), "gear_ratio must be >= 1");
  require(positive(J_hub), "J_hub must be > 0");
  require(positive(length_m), "length_m must be > 0");
  require(positive(EI), "EI must be > 0");
  require(positive(mass_per_length), "mass_per_length must be > 0");
  require(elements >= 1, "elements must be >= 1");
  require(non_negative(tip_mass), "tip_mass must be >= 0");
  require(non_negative(tip_inertia), "tip_inertia must be >= 0");
  require(non_negative(damping.zeta) && non_negative(damping.alpha) && non_negative(damping.beta),
          "damping coefficients must be >= 0");
  require(modes >= 0 && modes <= flexible_modes(),
          "modes must be from 0 (all) to " + std::to_string(flexible_modes()));
}

BeamFemMatrices beam_fem_matrices(const BeamFem& beam) {
  beam.check();
  const LinkMatrices link = link_matrices(beam);
  const Index q = beam.coordinates();
  const Index nw = q - 2;
  const double inv_n2 = 1.0 / (beam.gear_ratio * beam.gear_ratio);
  BeamFemMatrices out{Eigen::MatrixXd::Zero(q, q), Eigen::MatrixXd::Zero(q, q),
                      Eigen::MatrixXd::Zero(q, q)};
  out.M(0, 0) = beam.J_m;
  out.M.bottomRightCorner(q - 1, q - 1) = link.M * inv_n2;
  out.K.bottomRightCorner(nw, nw) = link.K.bottomRightCorner(nw, nw) * inv_n2;
  out.D.bottomRightCorner(nw, nw) =
      beam_damping(beam, link.M.bottomRightCorner(nw, nw), link.K.bottomRightCorner(nw, nw)) *
      inv_n2;
  add_gearbox(out.K, beam.k_g);
  add_gearbox(out.D, beam.d_g);
  return out;
}

BeamFemModel beam_fem_model(const BeamFem& beam) {
  const BeamFemMatrices fem = beam_fem_matrices(beam);
  const Index q = beam.coordinates();
  const Index all = beam.flexible_modes();
  const Index m = beam.modes == 0 ? all : beam.modes;
  const double L = beam.length_m;
  const double N = beam.gear_ratio;

  // docs/MATH.md §5 in modal coordinates, the rigid-body mode apart as decoupled_state_space
  // does for the chains of §4: the rigid rotation exactly (K r = D r = 0 hold entry by
  // entry), the flexible modes from K φ = ω² M φ, made M-orthogonal to it to rounding.
  Eigen::VectorXd rigid = Eigen::VectorXd::Zero(q);
  rigid.head(2).setOnes();
  rigid /= std::sqrt(beam.total_inertia());
  const Eigen::GeneralizedSelfAdjointEigenSolver<Eigen::MatrixXd> es(fem.K, fem.M);
  assert(es.info() == Eigen::Success);
  Eigen::MatrixXd flex = es.eigenvectors().rightCols(all);
  flex -= rigid * (rigid.transpose() * fem.M * flex);
  const Eigen::VectorXd omega2 = es.eigenvalues().tail(all);
  assert(omega2(0) > 0.0);

  // Output selections over q: motor angle, tip fake angle N(θ + w(L)/L), link-side hub
  // angle and tip deflection.
  Eigen::MatrixXd select = Eigen::MatrixXd::Zero(4, q);
  select(0, 0) = 1.0;
  select(1, 1) = 1.0;
  select(1, q - 2) = 1.0 / L;
  select(2, 1) = 1.0 / N;
  select(3, q - 2) = 1.0 / N;
  constexpr std::array<Index, 4> kDisplacementRows = {0, 3, kBeamHubRow, kBeamTipDeflectionRow};

  const Eigen::MatrixXd kept = flex.leftCols(m);
  const Eigen::VectorXd w2 = omega2.head(m);
  const Eigen::MatrixXd Xi = kept.transpose() * fem.D * kept;
  const Eigen::VectorXd b = kept.row(0).transpose();  // Φᵀ e_0

  BeamFemModel out;
  out.modes.resize(q, 1 + m);
  out.modes.col(0) = rigid;
  out.modes.rightCols(m) = kept;
  out.omega_rad_s = w2.cwiseSqrt();

  const Index n = 1 + m;  // configuration states
  StateSpace& s = out.system;
  s.A = Eigen::MatrixXd::Zero(2 * n, 2 * n);
  s.A.topRightCorner(n, n).setIdentity();
  s.A.block(n + 1, 1, m, m).diagonal() = -w2;
  s.A.bottomRightCorner(m, m) = -Xi;
  s.B = Eigen::VectorXd::Zero(2 * n);
  s.B(n) = rigid(0);
  s.B.tail(m) = b;

  s.C = Eigen::MatrixXd::Zero(6, 2 * n);
  s.D = Eigen::VectorXd::Zero(6);
  const Eigen::MatrixXd pos = select * out.modes;  // 4 × n
  for (std::size_t i = 0; i < kDisplacementRows.size(); ++i) {
    s.C.row(kDisplacementRows[i]).head(n) = pos.row(static_cast<Index>(i));
  }
  s.C.row(1).tail(n) = pos.row(0);  // vel_m
  s.C.row(2).segment(1, m) = -(b.transpose().array() * w2.transpose().array()).matrix();
  s.C.row(2).tail(m) = -b.transpose() * Xi;  // acc_m = e_0ᵀ q̈
  s.D(2) = rigid(0) * rigid(0) + b.squaredNorm();

  // Static correction: the truncated modes' response to a constant torque, Σ φ φ(0) / ω².
  if (m < all) {
    const Eigen::MatrixXd dropped = flex.rightCols(all - m);
    const Eigen::VectorXd static_gain =
        select * dropped *
        (dropped.row(0).transpose().array() / omega2.tail(all - m).array()).matrix();
    for (std::size_t i = 0; i < kDisplacementRows.size(); ++i) {
      s.D(kDisplacementRows[i]) = static_gain(static_cast<Index>(i));
    }
  }
  return out;
}

StateSpace beam_fem_state_space(const BeamFem& beam) {
  BeamFemModel model = beam_fem_model(beam);
  StateSpace s = std::move(model.system);
  s.C.conservativeResize(4, Eigen::NoChange);
  s.D.conservativeResize(4);
  return s;
}

}  // namespace frf
