#include "optimize/trust_region.hpp"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <unordered_map>
#include <unordered_set>

#include "core/config.hpp"
#include "core/progress.hpp"
#include "optimize/batch.hpp"
#include "optimize/latin_hypercube.hpp"
#include "optimize/smooth_problem.hpp"
#include "optimize/store.hpp"

namespace auger::optimize {

int default_initial_points(int d) { return std::max(2 * d + 1, (d + 1) * (d + 2) / 2 + 1); }

TrustRegionSettings trust_region_settings_from_config(const Config& cfg, std::uint64_t run_seed) {
  TrustRegionSettings s;
  constexpr std::int64_t kMaxBudget = 100000;
  s.budget = static_cast<int>(cfg.integer("optimize.budget", 1, kMaxBudget));
  s.initial_points = static_cast<int>(cfg.integer("optimize.initial_points", 0, kMaxBudget));
  s.batch_size = static_cast<int>(cfg.integer("optimize.batch_size", 1, 1024));
  s.surrogate =
      surrogate_kind_from_string(cfg.choice("optimize.surrogate", {"auto", "quadratic", "gp"}));
  s.radius = cfg.number("optimize.trust_radius", 1e-6, 1.0);
  s.radius_min = cfg.number("optimize.trust_radius_min", 1e-9, 1.0);
  s.radius_max = cfg.number("optimize.trust_radius_max", 1e-6, 1.0);
  if (s.radius_min > s.radius)
    cfg.fail("optimize.trust_radius_min", "a value <= optimize.trust_radius");
  if (s.radius_max < s.radius)
    cfg.fail("optimize.trust_radius_max", "a value >= optimize.trust_radius");
  s.shrink = cfg.number("optimize.shrink_factor", 0.01, 0.99);
  s.expand = cfg.number("optimize.expand_factor", 1.0, 10.0);
  s.ratio_poor = cfg.number("optimize.ratio_poor", 0.0, 1.0);
  s.ratio_good = cfg.number("optimize.ratio_good", 0.0, 10.0);
  if (s.ratio_good < s.ratio_poor)
    cfg.fail("optimize.ratio_good", "a value >= optimize.ratio_poor");
  s.tolerance = cfg.number("optimize.tolerance", 1e-9, 1.0);
  s.penalty = cfg.number("optimize.penalty", 0.0, 1e9);
  const std::int64_t seed =
      cfg.integer("optimize.seed", -1, std::numeric_limits<std::int64_t>::max());
  s.seed = seed < 0 ? run_seed : static_cast<std::uint64_t>(seed);
  return s;
}

namespace {

Eigen::Index idx(std::size_t i) { return static_cast<Eigen::Index>(i); }

/// min f^(u)/f_scale s.t. g^_j(u)/scale_j <= limit_j/scale_j inside the trust-region box.
class SurrogateSubproblem final : public SmoothProblem {
 public:
  SurrogateSubproblem(const Surrogate& f, std::vector<const Surrogate*> g,
                      const std::vector<ConstraintSpec>& specs, double f_scale, Eigen::VectorXd lo,
                      Eigen::VectorXd hi, Eigen::VectorXd start)
      : f_(f),
        g_(std::move(g)),
        specs_(specs),
        f_scale_(f_scale),
        lo_(std::move(lo)),
        hi_(std::move(hi)),
        start_(std::move(start)) {}
  int n() const override { return static_cast<int>(lo_.size()); }
  int m() const override { return static_cast<int>(g_.size()); }
  Eigen::VectorXd x_lower() const override { return lo_; }
  Eigen::VectorXd x_upper() const override { return hi_; }
  Eigen::VectorXd g_lower() const override {
    return Eigen::VectorXd::Constant(m(), -std::numeric_limits<double>::infinity());
  }
  Eigen::VectorXd g_upper() const override {
    Eigen::VectorXd u(m());
    for (int j = 0; j < m(); ++j)
      u(j) = specs_[static_cast<std::size_t>(j)].limit /
             specs_[static_cast<std::size_t>(j)].effective_scale();
    return u;
  }
  Eigen::VectorXd start() const override { return start_; }
  SmoothValues evaluate(const Eigen::VectorXd& u) const override {
    SmoothValues v;
    v.f = f_.predict(u) / f_scale_;
    v.grad_f = f_.gradient(u) / f_scale_;
    v.g.resize(m());
    v.jacobian.resize(m(), n());
    for (int j = 0; j < m(); ++j) {
      const double s = specs_[static_cast<std::size_t>(j)].effective_scale();
      v.g(j) = g_[static_cast<std::size_t>(j)]->predict(u) / s;
      v.jacobian.row(j) = g_[static_cast<std::size_t>(j)]->gradient(u).transpose() / s;
    }
    return v;
  }

 private:
  const Surrogate& f_;
  std::vector<const Surrogate*> g_;
  const std::vector<ConstraintSpec>& specs_;
  double f_scale_;
  Eigen::VectorXd lo_, hi_, start_;
};

nlohmann::json vec_json(const Eigen::VectorXd& v) {
  return std::vector<double>(v.data(), v.data() + v.size());
}

class Study {
 public:
  Study(const DesignSpace& space, Evaluator& evaluator, const TrustRegionSettings& s,
        const StudyOptions& o)
      : space_(space),
        evaluator_(evaluator),
        s_(s),
        o_(o),
        specs_(evaluator.constraints()),
        store_(o.store, space, specs_),
        progress_("optimize", s.budget, o.quiet) {}

  StudyResult run();

 private:
  double merit(double f, const Eigen::VectorXd& g) const {
    double violation = 0.0;
    for (std::size_t j = 0; j < specs_.size(); ++j)
      violation += std::max(0.0, (g(idx(j)) - specs_[j].limit) / specs_[j].effective_scale());
    return f / f_scale_ + s_.penalty * violation;
  }
  /// Evaluate the scaled points not yet in this study (cache first), within the budget.
  void run_points(const std::vector<Eigen::VectorXd>& scaled);
  const Evaluation* in_study(const Eigen::VectorXd& u) const {
    const auto it = position_.find(store_.key(space_.to_physical(u)));
    return it == position_.end() ? nullptr : &study_[it->second];
  }
  std::vector<std::size_t> ok_points() const {
    std::vector<std::size_t> ok;
    for (std::size_t i = 0; i < study_.size(); ++i)
      if (study_[i].ok) ok.push_back(i);
    return ok;
  }
  std::size_t best_point(const std::vector<std::size_t>& ok) const {
    return *std::min_element(ok.begin(), ok.end(), [&](std::size_t a, std::size_t b) {
      return merit(study_[a].objective, study_[a].constraints) <
             merit(study_[b].objective, study_[b].constraints);
    });
  }

  DesignSpace space_;
  Evaluator& evaluator_;
  TrustRegionSettings s_;
  StudyOptions o_;
  std::vector<ConstraintSpec> specs_;
  EvaluationStore store_;
  Progress progress_;
  std::vector<Evaluation> study_;  // the points of this study, in the order proposed
  std::unordered_map<std::string, std::size_t> position_;
  double f_scale_ = 1.0;
  int cached_ = 0, evaluated_ = 0;
};

void Study::run_points(const std::vector<Eigen::VectorXd>& scaled) {
  // The points new to this study, within the budget, in proposal order (physical units).
  std::vector<Eigen::VectorXd> accepted;
  std::unordered_set<std::string> seen;
  for (const auto& u : scaled) {
    if (study_.size() + accepted.size() >= static_cast<std::size_t>(s_.budget)) break;
    Eigen::VectorXd x = space_.to_physical(u.cwiseMax(0.0).cwiseMin(1.0));
    const std::string key = store_.key(x);
    if (position_.count(key) || !seen.insert(key).second) continue;
    accepted.push_back(std::move(x));
  }
  // Those the store lacks are evaluated (in parallel), each stored as it finishes.
  std::vector<Eigen::VectorXd> todo;
  std::unordered_set<std::string> todo_keys;
  for (const auto& x : accepted)
    if (!store_.find(x)) {
      todo.push_back(x);
      todo_keys.insert(store_.key(x));
    }
  if (!todo.empty()) {
    std::size_t finished = 0;
    evaluate_batch(evaluator_, todo, o_.threads, [&](std::size_t, const Evaluation& e) {
      store_.add(e);  // a study killed after this line keeps the point
      progress_.update(static_cast<double>(study_.size() + ++finished));
    });
  }
  for (const auto& x : accepted) {
    const std::string key = store_.key(x);
    (todo_keys.count(key) ? evaluated_ : cached_) += 1;
    position_[key] = study_.size();
    study_.push_back(*store_.find(x));
  }
  progress_.update(static_cast<double>(study_.size()));
}

StudyResult Study::run() {
  StudyResult r;
  const int d = space_.free_count();
  const int n0 =
      std::min(s_.initial_points > 0 ? s_.initial_points : default_initial_points(d), s_.budget);
  const Eigen::MatrixXd lhs = latin_hypercube(n0, d, s_.seed);
  std::vector<Eigen::VectorXd> first;
  for (Eigen::Index i = 0; i < lhs.rows(); ++i) first.push_back(lhs.row(i).transpose());
  run_points(first);
  {
    double sum = 0.0;
    int n = 0;
    for (const auto& e : study_)
      if (e.ok) {
        sum += std::abs(e.objective);
        ++n;
      }
    f_scale_ = n > 0 && sum > 0.0 ? sum / n : 1.0;
  }

  double radius = s_.radius;
  const std::size_t min_fit = static_cast<std::size_t>(std::max(3, d + 3));
  std::shared_ptr<const Surrogate> f_model;
  std::vector<std::shared_ptr<const Surrogate>> g_models;
  std::uint64_t infill_seed = s_.seed * 7919 + 1;
  for (int round = 1;; ++round) {
    if (study_.size() >= static_cast<std::size_t>(s_.budget)) {
      r.stop_reason = "budget";
      break;
    }
    const auto ok = ok_points();
    if (ok.size() < min_fit) {
      // Too many failures to fit a model: more space-filling points over the whole space.
      Eigen::MatrixXd existing(static_cast<Eigen::Index>(study_.size()), d);
      for (std::size_t i = 0; i < study_.size(); ++i)
        existing.row(idx(i)) = space_.to_scaled(study_[i].x).transpose();
      const Eigen::MatrixXd more =
          maximin_infill(existing, Eigen::VectorXd::Zero(d), Eigen::VectorXd::Ones(d),
                         static_cast<int>(min_fit - ok.size()), infill_seed++);
      const std::size_t before = study_.size();
      std::vector<Eigen::VectorXd> pts;
      for (Eigen::Index i = 0; i < more.rows(); ++i) pts.push_back(more.row(i).transpose());
      run_points(pts);
      if (study_.size() == before) {
        r.stop_reason = "no_feasible_model";
        break;
      }
      continue;
    }
    r.rounds = round;
    // Fit one surrogate per output on the successful points.
    Eigen::MatrixXd u(idx(ok.size()), d);
    Eigen::VectorXd yf(idx(ok.size()));
    Eigen::MatrixXd yg(idx(ok.size()), idx(specs_.size()));
    for (std::size_t i = 0; i < ok.size(); ++i) {
      const auto& e = study_[ok[i]];
      u.row(idx(i)) = space_.to_scaled(e.x).transpose();
      yf(idx(i)) = e.objective;
      yg.row(idx(i)) = e.constraints.transpose();
    }
    r.surrogates = nlohmann::json::object();
    auto note = [&](const std::string& name, const SurrogateFit& fit) {
      r.surrogates[name] = {{"chosen", fit.chosen},
                            {"loo_rmse_quadratic", fit.loo_rmse_quadratic},
                            {"loo_rmse_gp", fit.loo_rmse_gp}};
    };
    const SurrogateFit ffit = fit_surrogate(u, yf, s_.surrogate);
    note(evaluator_.objective_name(), ffit);
    f_model = ffit.model;
    g_models.clear();
    std::vector<const Surrogate*> g_raw;
    for (std::size_t j = 0; j < specs_.size(); ++j) {
      const SurrogateFit gfit = fit_surrogate(u, yg.col(idx(j)), s_.surrogate);
      note(specs_[j].name, gfit);
      g_models.push_back(gfit.model);
      g_raw.push_back(gfit.model.get());
    }
    auto predict_g = [&](const Eigen::VectorXd& p) {
      Eigen::VectorXd g(idx(specs_.size()));
      for (std::size_t j = 0; j < specs_.size(); ++j) g(idx(j)) = g_models[j]->predict(p);
      return g;
    };

    // The trust region around the best point so far, and the surrogate optimum inside it.
    const std::size_t centre_index = best_point(ok);
    const Evaluation centre = study_[centre_index];
    const Eigen::VectorXd c = space_.to_scaled(centre.x);
    const Eigen::VectorXd lo = (c.array() - radius).max(0.0), hi = (c.array() + radius).min(1.0);
    const SurrogateSubproblem sub(*f_model, g_raw, specs_, f_scale_, lo, hi, c);
    r.last_ipopt = solve_with_ipopt(sub);
    Eigen::VectorXd cand =
        r.last_ipopt.x.size() == d && r.last_ipopt.x.allFinite() ? r.last_ipopt.x : c;
    cand = cand.cwiseMax(lo).cwiseMin(hi);
    const double f_pred = f_model->predict(cand);
    const Eigen::VectorXd g_pred = predict_g(cand);
    const double merit_pred_cand = merit(f_pred, g_pred);
    const double merit_pred_centre = merit(f_model->predict(c), predict_g(c));
    const double merit_centre = merit(centre.objective, centre.constraints);

    // Evaluate the candidate with infill points inside the region (the batch of this round).
    Eigen::MatrixXd existing(idx(study_.size()), d);
    for (std::size_t i = 0; i < study_.size(); ++i)
      existing.row(idx(i)) = space_.to_scaled(study_[i].x).transpose();
    const bool cand_new = in_study(cand) == nullptr;
    std::vector<Eigen::VectorXd> batch;
    if (cand_new) {
      batch.push_back(cand);
      existing.conservativeResize(existing.rows() + 1, Eigen::NoChange);
      existing.row(existing.rows() - 1) = cand.transpose();
    }
    const int infill = s_.batch_size - (cand_new ? 1 : 0);
    const Eigen::MatrixXd extra = maximin_infill(existing, lo, hi, infill, infill_seed++);
    for (Eigen::Index i = 0; i < extra.rows(); ++i) batch.push_back(extra.row(i).transpose());
    const std::size_t before = study_.size();
    run_points(batch);
    const Evaluation* got = in_study(cand);

    nlohmann::json h;
    h["round"] = round;
    h["centre"] = vec_json(centre.x);
    h["radius"] = radius;
    h["candidate"] = vec_json(space_.to_physical(cand));
    h["predicted"] = {{"objective", f_pred}, {"constraints", vec_json(g_pred)}};
    h["ipopt_status"] = r.last_ipopt.status;
    h["ipopt_iterations"] = r.last_ipopt.iterations;
    h["surrogates"] = r.surrogates;

    bool agree = false, converged = false;
    double rho = 0.0;
    // The trust region holds the step back where the candidate sits on a face of the region that
    // is not a design bound.
    bool held_by_region = false;
    for (int i = 0; i < d; ++i) {
      constexpr double kOnFace = 1e-6;
      if ((cand(i) - lo(i) < kOnFace && lo(i) > kOnFace) ||
          (hi(i) - cand(i) < kOnFace && hi(i) < 1.0 - kOnFace))
        held_by_region = true;
    }
    if (got != nullptr && got->ok) {
      const double merit_cand = merit(got->objective, got->constraints);
      const double predicted_reduction = merit_pred_centre - merit_pred_cand;
      const double actual_reduction = merit_centre - merit_cand;
      constexpr double kNoPredictedReduction = 1e-12;
      rho = predicted_reduction > kNoPredictedReduction ? actual_reduction / predicted_reduction
                                                        : (actual_reduction >= 0.0 ? 1.0 : 0.0);
      agree = std::abs(f_pred - got->objective) <=
              s_.tolerance * std::max(std::abs(got->objective), 1e-12 * f_scale_);
      for (std::size_t j = 0; j < specs_.size(); ++j)
        agree = agree && std::abs(g_pred(idx(j)) - got->constraints(idx(j))) <=
                             s_.tolerance * specs_[j].effective_scale();
      // The surrogate optimum must also have settled next to the best point: a step of at most
      // `tolerance` of each variable's range (scaled units).
      const double step = (cand - c).lpNorm<Eigen::Infinity>();
      converged = agree && !held_by_region && step <= s_.tolerance &&
                  merit_cand <= merit_centre + s_.tolerance;
      h["step"] = step;
      h["actual"] = {
          {"objective", got->objective}, {"constraints", vec_json(got->constraints)}, {"ok", true}};
    } else {
      h["actual"] = {{"ok", false},
                     {"error", got ? got->error : std::string("not evaluated (budget)")}};
    }
    h["ratio"] = rho;
    h["agree"] = agree;
    std::string action = "keep";
    if (converged) {
      action = "converged";
    } else if (got == nullptr || !got->ok || rho < s_.ratio_poor) {
      radius *= s_.shrink;
      action = "shrink";
    } else if (rho > s_.ratio_good && held_by_region) {
      radius = std::min(radius * s_.expand, s_.radius_max);
      action = "expand";
    }
    if (!converged && study_.size() == before && action != "shrink") {
      // Nothing new was learnt this round (every point already known): a smaller region is
      // the only way forward, and it ends the loop through trust_radius_min.
      radius *= s_.shrink;
      action = "shrink";
    }
    h["action"] = action;
    h["evaluations"] = study_.size();
    r.history.push_back(h);
    spdlog::debug("optimize round {}: radius {:.4g}, predicted {:.6g}, actual {}, ratio {:.3g}, {}",
                  round, radius, f_pred, got && got->ok ? got->objective : std::nan(""), rho,
                  action);

    if (converged) {
      r.converged = true;
      r.stop_reason = "converged";
      r.optimum = *got;
      break;
    }
    if (radius < s_.radius_min) {
      r.stop_reason = "trust_region_collapsed";
      break;
    }
  }

  const auto ok = ok_points();
  if (!r.converged && !ok.empty()) r.optimum = study_[best_point(ok)];
  if (!ok.empty() && r.optimum.x.size() > 0) {
    r.optimum_scaled = space_.to_scaled(r.optimum.x);
    if (f_model) {
      r.predicted_objective = f_model->predict(r.optimum_scaled);
      r.predicted_constraints.resize(idx(specs_.size()));
      for (std::size_t j = 0; j < specs_.size(); ++j)
        r.predicted_constraints(idx(j)) = g_models[j]->predict(r.optimum_scaled);
    }
  }
  r.evaluations = static_cast<int>(study_.size());
  r.evaluations_new = evaluated_;
  r.evaluations_cached = cached_;
  r.evaluations_failed = static_cast<int>(study_.size() - ok.size());
  r.final_radius = radius;
  progress_.finish();
  return r;
}

}  // namespace

StudyResult run_trust_region(const DesignSpace& space, Evaluator& evaluator,
                             const TrustRegionSettings& settings, const StudyOptions& options) {
  space.check();  // before the store is opened with it
  Study study(space, evaluator, settings, options);
  return study.run();
}

}  // namespace auger::optimize
