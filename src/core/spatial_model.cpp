/// @file
/// The spatial model of a robot description (see spatial_model.hpp), and the
/// one instantiation of ReducedModel for double.
#include "hosmo/core/spatial_model.hpp"

#include <algorithm>
#include <mutex>
#include <vector>

#include "hosmo/core/dispatch.hpp"
#include "hosmo/core/error.hpp"

namespace hosmo {

template class ReducedModel<SpatialChain<double, 2>>;
template class ReducedModel<SpatialChain<double, 3>>;
template class ReducedModel<SpatialChain<double, 4>>;
template class ReducedModel<SpatialChain<double, 5>>;
template class ReducedModel<SpatialChain<double, 6>>;
template class ReducedModel<SpatialChain<double, 7>>;

Eigen::VectorXd select_standard(int n, const Eigen::VectorXd& standard,
                                const RegressorExtras& extras) {
  Eigen::VectorXd out(spatial_parameter_count(n, extras));
  out.head(11 * n) = standard.head(11 * n);
  int at = 11 * n, from = 11 * n;
  for (bool on : {extras.coulomb, extras.armature, extras.offset}) {
    if (on) out.segment(at, n) = standard.segment(from, n), at += n;
    from += n;
  }
  return out;
}

namespace {
/// The regressor spatial_base factors: 400 seeded states, q in ±π.
Eigen::MatrixXd spatial_samples(const SpatialDescription& s, const RegressorExtras& extras,
                                double coulomb_velocity, std::vector<std::string>& names) {
  const int n = static_cast<int>(s.joints.size());
  return dispatch_chain_joints(n, [&](auto nc) {
    constexpr int N = decltype(nc)::value;
    const SpatialChain<double, N> chain(chain_geometry<N>(s, coulomb_velocity),
                                        ChainParameters<double, N>{}, extras);
    const Eigen::VectorXd hi = Eigen::VectorXd::Constant(N, M_PI);
    names = chain.parameter_names();
    return stacked_regressor(chain, -hi, hi, 2.0, 5.0, 400, 1);
  });
}
}  // namespace

std::shared_ptr<const BaseParameters> spatial_base(const SpatialDescription& s,
                                                   const RegressorExtras& extras,
                                                   double coulomb_velocity) {
  std::vector<std::string> names;
  const Eigen::MatrixXd W = spatial_samples(s, extras, coulomb_velocity, names);
  auto b = std::make_shared<BaseParameters>(base_parameters_from(W, names, 1e-8));
  b->extras = extras;
  return b;
}

std::shared_ptr<const BaseParameters> spatial_base_named(const SpatialDescription& s,
                                                         const RegressorExtras& extras,
                                                         double coulomb_velocity,
                                                         const std::vector<std::string>& base) {
  std::vector<std::string> names;
  const Eigen::MatrixXd W = spatial_samples(s, extras, coulomb_velocity, names);
  std::vector<int> independent;
  for (const std::string& full : base) {
    std::string own = full;
    auto it = std::find(names.begin(), names.end(), own);
    if (it == names.end() && !own.empty() && own.back() == 'R') {
      own.pop_back();
      it = std::find(names.begin(), names.end(), own);
    }
    if (it == names.end()) throw InputError("'" + full + "' is not a standard parameter");
    independent.push_back(static_cast<int>(it - names.begin()));
  }
  auto b = std::make_shared<BaseParameters>(base_parameters_with(W, names, independent, 1e-8));
  if (b->rank != static_cast<int>(base.size()) || b->names != base)
    throw InputError("the names do not say which parameters are folded into which");
  b->extras = extras;
  return b;
}

std::shared_ptr<const BaseParameters> base_for(const RobotDescription& r,
                                               const RegressorExtras& extras) {
  if (!r.spatial) return nullptr;
  if (r.base && r.base->extras == extras) return r.base;
  // The base set of one description for other extras is asked for again
  // and again (every with_model of an identification): found once per
  // (description, extras, v_c), deterministically, and kept while the
  // description lives.
  struct Entry {
    std::weak_ptr<const SpatialDescription> spatial;
    RegressorExtras extras;
    double coulomb_velocity;
    std::shared_ptr<const BaseParameters> base;
  };
  static std::mutex mutex;
  static std::vector<Entry> cache;
  {
    const std::lock_guard<std::mutex> lock(mutex);
    std::erase_if(cache, [](const Entry& e) { return e.spatial.expired(); });
    for (const Entry& e : cache)
      if (e.spatial.lock() == r.spatial && e.extras == extras &&
          e.coulomb_velocity == r.coulomb_velocity)
        return e.base;
  }
  auto base = spatial_base(*r.spatial, extras, r.coulomb_velocity);
  const std::lock_guard<std::mutex> lock(mutex);
  cache.push_back({r.spatial, extras, r.coulomb_velocity, base});
  return base;
}

void set_nominal_base_parameters(RobotDescription& r) {
  if (!r.spatial) throw std::invalid_argument("set_nominal_base_parameters: not a spatial robot");
  const SpatialDescription& s = *r.spatial;
  r.base = spatial_base(s, r.extras, r.coulomb_velocity);
  const Eigen::VectorXd pi = select_standard(r.joints, s.standard, r.extras);
  const Eigen::VectorXd var = select_standard(r.joints, s.standard_variance, r.extras);
  r.parameter_names = r.base->names;
  r.parameters = r.base->combination * pi;
  r.variances =
      (r.base->combination * var.asDiagonal() * r.base->combination.transpose()).diagonal();
}

}  // namespace hosmo
