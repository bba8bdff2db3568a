/// @file
/// Numerical base parameters (see base_parameters.hpp).
#include "hosmo/core/base_parameters.hpp"

#include <Eigen/Householder>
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
  const long m = W.rows(), p = W.cols();
  if (static_cast<long>(names.size()) != p)
    throw InputError("base parameters: " + std::to_string(names.size()) + " names for " +
                     std::to_string(p) + " regressor columns");
  // Householder QR with column pivoting of the unit-column regressor (so
  // that the rank decision does not depend on units; a column with no
  // effect stays zero).  The pivot is the column of largest residual norm;
  // columns within a relative kTie of it are a tie, broken by the lower
  // standard index.  Many ties are exact (columns that differ by a
  // symmetry of the chain), and breaking them by rounding made the base set
  // depend on the last bits of the regressor: on how a build sums.
  constexpr double kTie = 1e-6;
  Eigen::MatrixXd A = W * column_scales(W).asDiagonal();
  std::vector<int> perm(static_cast<std::size_t>(p));
  for (long j = 0; j < p; ++j) perm[static_cast<std::size_t>(j)] = static_cast<int>(j);
  Eigen::VectorXd norms(p);
  double r0 = 0.0;
  long r = 0;
  for (long k = 0; k < std::min(m, p); ++k) {
    for (long j = k; j < p; ++j) norms(j) = A.col(j).tail(m - k).norm();
    const double best = norms.segment(k, p - k).maxCoeff();
    if (k == 0) r0 = best;
    if (!(best > tolerance * r0) || best == 0.0) break;
    long pick = -1;
    for (long j = k; j < p; ++j)
      if (norms(j) >= (1.0 - kTie) * best &&
          (pick < 0 || perm[static_cast<std::size_t>(j)] < perm[static_cast<std::size_t>(pick)]))
        pick = j;
    if (pick != k) {
      A.col(k).swap(A.col(pick));
      std::swap(perm[static_cast<std::size_t>(k)], perm[static_cast<std::size_t>(pick)]);
    }
    double tau = 0.0, beta = 0.0;
    Eigen::VectorXd essential(m - k - 1);
    A.col(k).tail(m - k).makeHouseholder(essential, tau, beta);
    A(k, k) = beta;
    A.col(k).tail(m - k - 1).setZero();
    if (k + 1 < p) {
      Eigen::VectorXd work(p - k - 1);
      A.block(k, k + 1, m - k, p - k - 1).applyHouseholderOnTheLeft(essential, tau, work.data());
    }
    r = k + 1;
  }
  const std::vector<int> independent(perm.begin(), perm.begin() + r);
  return base_parameters_with(W, names, independent, tolerance);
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
