/// @file
/// Numerical base parameters (see base_parameters.hpp).
#include "hosmo/core/base_parameters.hpp"

#include <Eigen/QR>
#include <algorithm>
#include <cmath>
#include <cstdio>

#include "hosmo/core/error.hpp"

namespace hosmo {

namespace {

/// Each base parameter's name (its independent parameter's, with the
/// suffix R when others are folded into it) and its definition.
void name_base_parameters(BaseParameters& b, const std::vector<std::string>& names) {
  const long p = b.combination.cols();
  b.names.clear();
  b.definitions.clear();
  for (int i = 0; i < b.rank; ++i) {
    const std::string& own =
        names[static_cast<std::size_t>(b.independent[static_cast<std::size_t>(i)])];
    std::string s = own;
    for (long j = 0; j < p; ++j) {
      const double k = b.combination(i, j);
      if (j == b.independent[static_cast<std::size_t>(i)] || k == 0.0) continue;
      char buf[48];
      if (std::abs(std::abs(k) - 1.0) < 1e-9)
        std::snprintf(buf, sizeof buf, " %s ", k < 0 ? "-" : "+");
      else
        std::snprintf(buf, sizeof buf, " %s %.6g ", k < 0 ? "-" : "+", std::abs(k));
      s += buf + names[static_cast<std::size_t>(j)];
    }
    b.names.push_back(s == own ? own : own + "R");
    b.definitions.push_back(s);
  }
}

/// Unit-norm column scales of W; a column with no effect gets 0.
Eigen::VectorXd column_scales(const Eigen::MatrixXd& W) {
  const Eigen::VectorXd norms = W.colwise().norm().transpose();
  const double top = norms.size() > 0 ? norms.maxCoeff() : 0.0;
  Eigen::VectorXd scale(W.cols());
  for (long j = 0; j < W.cols(); ++j) scale(j) = norms(j) > 1e-12 * top ? 1.0 / norms(j) : 0.0;
  return scale;
}

}  // namespace

BaseParameters base_parameters_from(const Eigen::MatrixXd& W, const std::vector<std::string>& names,
                                    double tolerance) {
  const long p = W.cols();
  if (static_cast<long>(names.size()) != p)
    throw InputError("base parameters: " + std::to_string(names.size()) + " names for " +
                     std::to_string(p) + " regressor columns");
  // Scale the columns to unit norm so that the rank decision does not depend
  // on units; a zero column (a parameter with no effect) stays zero.
  const Eigen::VectorXd scale = column_scales(W);
  const Eigen::MatrixXd Ws = W * scale.asDiagonal();
  const Eigen::ColPivHouseholderQR<Eigen::MatrixXd> qr(Ws);
  const Eigen::MatrixXd R =
      qr.matrixR().topLeftCorner(std::min(W.rows(), p), p).template triangularView<Eigen::Upper>();
  const double r0 = std::abs(R(0, 0));
  int r = 0;
  while (r < std::min<long>(W.rows(), p) && std::abs(R(r, r)) > tolerance * r0) ++r;
  BaseParameters b;
  b.rank = r;
  b.standard_names = names;
  const auto perm = qr.colsPermutation().indices();
  // K in scaled units: R11⁻¹ R12 (W_dep s_dep = W_ind s_ind K); in standard
  // units the coefficient of θ_dep in β_ind is K_ij · s_ind / s_dep.
  const Eigen::MatrixXd K =
      R.topLeftCorner(r, r).triangularView<Eigen::Upper>().solve(R.block(0, r, r, p - r));
  // β in the standard parameters' order (the pivot order is the QR's business).
  std::vector<int> order(static_cast<std::size_t>(r));
  for (int i = 0; i < r; ++i) order[static_cast<std::size_t>(i)] = i;
  std::sort(order.begin(), order.end(), [&](int x, int y) { return perm(x) < perm(y); });
  b.combination = Eigen::MatrixXd::Zero(r, p);
  for (int row = 0; row < r; ++row) {
    const int i = order[static_cast<std::size_t>(row)];
    const int ind = perm(i);
    b.independent.push_back(ind);
    b.combination(row, ind) = 1.0;
    for (long j = 0; j < p - r; ++j) {
      const int dep = perm(r + j);
      if (scale(dep) == 0.0) continue;  // no effect at all: not part of any base parameter
      const double k = K(i, j) * scale(ind) / scale(dep);
      if (std::abs(K(i, j)) > 1e-9) b.combination(row, dep) = k;
    }
  }
  name_base_parameters(b, names);
  const Eigen::VectorXd d = R.diagonal().head(r).cwiseAbs();
  b.condition_number = r > 0 ? d.maxCoeff() / d.minCoeff() : 0.0;
  return b;
}

BaseParameters base_parameters_with(const Eigen::MatrixXd& W, const std::vector<std::string>& names,
                                    const std::vector<int>& independent, double tolerance) {
  const long p = W.cols();
  if (static_cast<long>(names.size()) != p)
    throw InputError("base parameters: " + std::to_string(names.size()) + " names for " +
                     std::to_string(p) + " regressor columns");
  const long r = static_cast<long>(independent.size());
  std::vector<bool> chosen(static_cast<std::size_t>(p), false);
  for (int j : independent) {
    if (j < 0 || j >= p || chosen[static_cast<std::size_t>(j)])
      throw InputError("base parameters: the independent parameters must be distinct columns");
    chosen[static_cast<std::size_t>(j)] = true;
  }
  const Eigen::VectorXd scale = column_scales(W);
  Eigen::MatrixXd Wi(W.rows(), r);
  for (long i = 0; i < r; ++i) {
    const int j = independent[static_cast<std::size_t>(i)];
    if (scale(j) == 0.0)
      throw InputError("base parameters: " + names[static_cast<std::size_t>(j)] +
                       " has no effect on the torques, so it cannot be a base parameter");
    Wi.col(i) = W.col(j) * scale(j);
  }
  // The chosen columns must be independent (rank r by the same tolerance as
  // Gautier's QR) and span every other column (the whole regressor's rank is r).
  const Eigen::ColPivHouseholderQR<Eigen::MatrixXd> qr(Wi);
  const auto Ri = qr.matrixR().topLeftCorner(std::min(W.rows(), r), r);
  const double r0 = r > 0 ? std::abs(Ri(0, 0)) : 0.0;
  for (long i = 0; i < std::min(W.rows(), r); ++i)
    if (!(std::abs(Ri(i, i)) > tolerance * r0))
      throw InputError("base parameters: the chosen parameters are not independent");
  if (W.rows() < r) throw InputError("base parameters: fewer regressor rows than parameters");
  BaseParameters b;
  b.rank = static_cast<int>(r);
  b.standard_names = names;
  b.independent = independent;
  std::sort(b.independent.begin(), b.independent.end());
  for (long i = 0; i < r; ++i)
    Wi.col(i) = W.col(b.independent[static_cast<std::size_t>(i)]) *
                scale(b.independent[static_cast<std::size_t>(i)]);
  const Eigen::ColPivHouseholderQR<Eigen::MatrixXd> qs(Wi);
  b.combination = Eigen::MatrixXd::Zero(r, p);
  for (long i = 0; i < r; ++i) b.combination(i, b.independent[static_cast<std::size_t>(i)]) = 1.0;
  for (long j = 0; j < p; ++j) {
    if (chosen[static_cast<std::size_t>(j)] || scale(j) == 0.0) continue;
    const Eigen::VectorXd wj = W.col(j) * scale(j);
    const Eigen::VectorXd k = qs.solve(wj);
    if ((Wi * k - wj).norm() > 1e3 * tolerance)
      throw InputError("base parameters: " + names[static_cast<std::size_t>(j)] +
                       " is not a combination of the chosen parameters");
    for (long i = 0; i < r; ++i)
      if (std::abs(k(i)) > 1e-9)
        b.combination(i, j) = k(i) * scale(b.independent[static_cast<std::size_t>(i)]) / scale(j);
  }
  name_base_parameters(b, names);
  const Eigen::VectorXd d = qs.matrixR().diagonal().head(r).cwiseAbs();
  b.condition_number = r > 0 ? d.maxCoeff() / d.minCoeff() : 0.0;
  return b;
}

}  // namespace hosmo
