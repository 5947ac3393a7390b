// SPDX-License-Identifier: GPL-3.0-or-later
// Bounded global search for the full-FRF fit (docs/MATH.md §8: NLopt when the start is poor).
#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include <nlopt.h>

#include "fit_model.hpp"

namespace match::detail {
namespace {

constexpr int kGlobalEvaluationsPerVariable = 400;
constexpr int kLocalEvaluationsPerVariable = 4000;
constexpr double kLocalStep = 0.1;  // BOBYQA's first trust radius in each variable, at most

struct Objective {
  const std::function<double(const double*)>* cost;
  int evaluations = 0;
};

double objective(unsigned /*n*/, const double* x, double* gradient, void* data) {
  auto* o = static_cast<Objective*>(data);
  ++o->evaluations;
  if (gradient != nullptr) return std::numeric_limits<double>::infinity();  // not used
  const double c = (*o->cost)(x);
  return std::isfinite(c) ? c : std::numeric_limits<double>::infinity();
}

using Optimizer = std::unique_ptr<nlopt_opt_s, decltype(&nlopt_destroy)>;

Optimizer make(nlopt_algorithm algorithm, const std::vector<double>& lower,
               const std::vector<double>& upper, Objective& o) {
  Optimizer opt(nlopt_create(algorithm, static_cast<unsigned>(lower.size())), &nlopt_destroy);
  nlopt_set_lower_bounds(opt.get(), lower.data());
  nlopt_set_upper_bounds(opt.get(), upper.data());
  nlopt_set_min_objective(opt.get(), objective, &o);
  return opt;
}

bool success(nlopt_result r) {
  return r == NLOPT_SUCCESS || r == NLOPT_FTOL_REACHED || r == NLOPT_XTOL_REACHED ||
         r == NLOPT_STOPVAL_REACHED;
}

}  // namespace

SearchResult global_search(const std::function<double(const double*)>& cost, std::vector<double>& x,
                           const std::vector<double>& lower, const std::vector<double>& upper) {
  const int n = static_cast<int>(x.size());
  Objective o{&cost};
  SearchResult out;

  // Stage 1: DIRECT-L over the whole box (it samples the box's centre first).
  std::vector<double> best = x;
  double best_cost = cost(x.data());
  {
    Optimizer opt = make(NLOPT_GN_DIRECT_L, lower, upper, o);
    nlopt_set_maxeval(opt.get(), kGlobalEvaluationsPerVariable * n);
    std::vector<double> y(lower.size());
    for (std::size_t i = 0; i < y.size(); ++i) y[i] = 0.5 * (lower[i] + upper[i]);
    double c = std::numeric_limits<double>::infinity();
    const nlopt_result r = nlopt_optimize(opt.get(), y.data(), &c);
    if (r > 0 && c < best_cost) {
      best = y;
      best_cost = c;
    }
  }

  // Stage 2: BOBYQA from the better point, in the same box.
  Optimizer opt = make(NLOPT_LN_BOBYQA, lower, upper, o);
  nlopt_set_maxeval(opt.get(), kLocalEvaluationsPerVariable * n);
  nlopt_set_ftol_rel(opt.get(), 1e-15);
  nlopt_set_xtol_rel(opt.get(), 1e-11);
  std::vector<double> step(x.size());
  for (std::size_t i = 0; i < step.size(); ++i) {
    step[i] = std::min(kLocalStep, 0.25 * (upper[i] - lower[i]));
  }
  nlopt_set_initial_step(opt.get(), step.data());
  double c = best_cost;
  const nlopt_result r = nlopt_optimize(opt.get(), best.data(), &c);
  out.evaluations = o.evaluations + 1;
  if (r == NLOPT_ROUNDOFF_LIMITED || success(r)) {
    // Round-off limited: the cost no longer changes in double precision, a converged end.
    out.converged = std::isfinite(c);
    x = best;
    out.message =
        "NLopt GN_DIRECT_L + LN_BOBYQA, " + std::to_string(out.evaluations) + " cost evaluations";
  } else if (r == NLOPT_MAXEVAL_REACHED) {
    x = best;
    out.message = "NLopt LN_BOBYQA stopped after " + std::to_string(out.evaluations) +
                  " cost evaluations without converging";
  } else {
    out.message = "NLopt LN_BOBYQA failed (" + std::string(nlopt_result_to_string(r)) + ")";
  }
  return out;
}

}  // namespace match::detail
