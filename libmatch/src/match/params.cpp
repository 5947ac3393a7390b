// SPDX-License-Identifier: GPL-3.0-or-later
#include "match/params.hpp"

#include <cmath>

#include "common/enum_names.hpp"
#include "frf/error.hpp"

namespace match {
namespace {

using Complex = std::complex<double>;

void check_positive(double v, const char* name) {
  if (!std::isfinite(v)) throw frf::InputError("", 0, name, "must be finite");
  if (!(v > 0.0)) {
    throw frf::InputError("", 0, name, "must be positive, got " + frf::format_double(v));
  }
}

void check_non_negative(double v, const char* name) {
  if (!std::isfinite(v)) throw frf::InputError("", 0, name, "must be finite");
  if (!(v >= 0.0)) {
    throw frf::InputError("", 0, name, "must not be negative, got " + frf::format_double(v));
  }
}

// docs/MATH.md §3's D(s), highest power first (Horner).
Complex three_mass_denominator(const ThreeMassParams& p, Complex s) {
  const double Jt = p.total_inertia();
  const double d4 = p.J_m * p.J_g * p.J_l;
  const double d3 =
      p.J_g * p.J_l * p.d_g + p.J_m * p.J_g * p.d_l + p.J_m * p.J_l * p.d_g + p.J_m * p.J_l * p.d_l;
  const double d2 = p.J_g * p.J_l * p.k_g + p.J_m * p.J_g * p.k_l + p.J_m * p.J_l * p.k_g +
                    p.J_m * p.J_l * p.k_l + Jt * p.d_g * p.d_l;
  const double d1 = Jt * (p.d_g * p.k_l + p.d_l * p.k_g);
  const double d0 = Jt * p.k_g * p.k_l;
  return (((d4 * s + d3) * s + d2) * s + d1) * s + d0;
}

}  // namespace

constexpr frfkit::EnumNames<ModelType, 2> kModelNames{
    {{{ModelType::two_mass, "two_mass"}, {ModelType::three_mass, "three_mass"}}}};

std::string_view to_string(ModelType m) { return kModelNames.name(m); }

std::optional<ModelType> model_type_from_string(std::string_view name) {
  return kModelNames.value(name);
}

Complex TwoMassParams::motor_frf(Complex s) const {
  const double Jt = total_inertia();
  return (J_g * s * s + d_g * s + k_g) / (J_m * J_g * s * s + Jt * d_g * s + Jt * k_g);
}

Complex TwoMassParams::link_frf(Complex s) const {
  const double Jt = total_inertia();
  return (d_g * s + k_g) / (J_m * J_g * s * s + Jt * d_g * s + Jt * k_g);
}

frf::Chain TwoMassParams::chain() const {
  return frf::two_mass_chain({.J_m = J_m, .J_g = J_g, .k_g = k_g, .d_g = d_g});
}

void TwoMassParams::validate() const {
  check_positive(J_m, "J_m");
  check_positive(J_g, "J_g");
  check_positive(k_g, "k_g");
  check_non_negative(d_g, "d_g");
}

Complex ThreeMassParams::motor_frf(Complex s) const {
  const double n4 = J_g * J_l;
  const double n3 = J_g * d_l + J_l * d_g + J_l * d_l;
  const double n2 = J_g * k_l + J_l * k_g + J_l * k_l + d_g * d_l;
  const double n1 = d_g * k_l + d_l * k_g;
  const double n0 = k_g * k_l;
  return ((((n4 * s + n3) * s + n2) * s + n1) * s + n0) / three_mass_denominator(*this, s);
}

Complex ThreeMassParams::link_frf(Complex s) const {
  return (d_g * s + k_g) * (d_l * s + k_l) / three_mass_denominator(*this, s);
}

frf::Chain ThreeMassParams::chain() const {
  return frf::three_mass_chain(
      {.J_m = J_m, .J_g = J_g, .J_l = J_l, .k_g = k_g, .k_l = k_l, .d_g = d_g, .d_l = d_l});
}

void ThreeMassParams::validate() const {
  check_positive(J_m, "J_m");
  check_positive(J_g, "J_g");
  check_positive(J_l, "J_l");
  check_positive(k_g, "k_g");
  check_positive(k_l, "k_l");
  check_non_negative(d_g, "d_g");
  check_non_negative(d_l, "d_l");
}

}  // namespace match
