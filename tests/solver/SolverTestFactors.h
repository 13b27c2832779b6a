#pragma once
// Small factors used only by the solver tests: they exercise the generic core without any GP or
// robot knowledge.

#include <Eigen/Core>

#include <cmath>
#include <vector>

#include "posh/solver/Factor.h"
#include "posh/solver/Problem.h"

namespace posh::solver::testing {

/// Linear factor e = sum_k A_k x_k - b (already whitened).
class LinearFactor final : public Factor {
 public:
  LinearFactor(std::vector<Key> keys, std::vector<Eigen::MatrixXd> A, Eigen::VectorXd b)
      : Factor(std::move(keys), static_cast<int>(b.size())), A_(std::move(A)), b_(std::move(b)) {}
  int evaluate(const double* const* x, int n, double* error,
               double* const* jacobians) const override {
    const int rows = static_cast<int>(b_.size());
    Eigen::Map<Eigen::VectorXd> e(error, rows);
    e = -b_;
    for (std::size_t k = 0; k < A_.size(); ++k) {
      e += A_[k] * Eigen::Map<const Eigen::VectorXd>(x[k], n);
      if (jacobians) JacobianMap<Eigen::Dynamic, Eigen::Dynamic>(jacobians[k], rows, n) = A_[k];
    }
    return rows;
  }
  bool constantJacobian() const override { return true; }
  const std::vector<Eigen::MatrixXd>& A() const { return A_; }
  const Eigen::VectorXd& b() const { return b_; }

 private:
  std::vector<Eigen::MatrixXd> A_;
  Eigen::VectorXd b_;
};

/// Rosenbrock as least squares on one 2-vector: e = [10 (y - x^2), 1 - x]; optimum (1, 1).
class RosenbrockFactor final : public Factor {
 public:
  explicit RosenbrockFactor(Key key) : Factor({key}, 2) {}
  int evaluate(const double* const* x, int, double* error,
               double* const* jacobians) const override {
    const double a = x[0][0], b = x[0][1];
    error[0] = 10.0 * (b - a * a);
    error[1] = 1.0 - a;
    if (jacobians) {
      JacobianMap<2, 2> J(jacobians[0]);
      J << -20.0 * a, 10.0, -1.0, 0.0;
    }
    return 2;
  }
};

/// Range between two 2D points (first two components of each block): e = (|p_i - p_j| - r) / s.
class RangeFactor final : public Factor {
 public:
  RangeFactor(Key i, Key j, double range, double sigma)
      : Factor({i, j}, 1), range_(range), sigma_(sigma) {}
  int evaluate(const double* const* x, int n, double* error,
               double* const* jacobians) const override {
    const Eigen::Vector2d d(x[0][0] - x[1][0], x[0][1] - x[1][1]);
    const double r = d.norm();
    error[0] = (r - range_) / sigma_;
    if (jacobians) {
      const Eigen::Vector2d u = d / (r * sigma_);
      for (int c = 0; c < n; ++c) jacobians[0][c] = jacobians[1][c] = 0.0;
      jacobians[0][0] = u[0];
      jacobians[0][1] = u[1];
      jacobians[1][0] = -u[0];
      jacobians[1][1] = -u[1];
    }
    return 1;
  }

 private:
  double range_, sigma_;
};

/// Unary prior e = (x - m) / sigma.
class TestPrior final : public Factor {
 public:
  TestPrior(Key key, Eigen::VectorXd m, double sigma)
      : Factor({key}, static_cast<int>(m.size())), m_(std::move(m)), sigma_(sigma) {}
  int evaluate(const double* const* x, int n, double* error,
               double* const* jacobians) const override {
    for (int r = 0; r < n; ++r) error[r] = (x[0][r] - m_[r]) / sigma_;
    if (jacobians) {
      JacobianMap<Eigen::Dynamic, Eigen::Dynamic> J(jacobians[0], n, n);
      J.setIdentity();
      J /= sigma_;
    }
    return n;
  }

 private:
  Eigen::VectorXd m_;
  double sigma_;
};

/// A hinge with a varying number of rows: one row per component of x_i - x_j exceeding
/// `threshold` (e = x_i[c] - x_j[c] - threshold for those c only), at most the block size.
class VariableRowsFactor final : public Factor {
 public:
  VariableRowsFactor(Key i, Key j, int block_dim, double threshold)
      : Factor({i, j}, block_dim), threshold_(threshold) {}
  int evaluate(const double* const* x, int n, double* error,
               double* const* jacobians) const override {
    int rows = 0;
    for (int c = 0; c < n; ++c) {
      const double v = x[0][c] - x[1][c] - threshold_;
      if (v <= 0.0) continue;
      error[rows] = v;
      if (jacobians) {
        for (int k = 0; k < n; ++k) jacobians[0][rows * n + k] = jacobians[1][rows * n + k] = 0.0;
        jacobians[0][rows * n + c] = 1.0;
        jacobians[1][rows * n + c] = -1.0;
      }
      ++rows;
    }
    return rows;
  }

 private:
  double threshold_;
};

/// Error that is NaN (with NaN Jacobian) everywhere: the optimiser must survive it.
class NanFactor final : public Factor {
 public:
  explicit NanFactor(Key key, int n) : Factor({key}, n) {}
  int evaluate(const double* const*, int n, double* error,
               double* const* jacobians) const override {
    for (int r = 0; r < n; ++r) error[r] = std::nan("");
    if (jacobians)
      for (int r = 0; r < n * n; ++r) jacobians[0][r] = std::nan("");
    return n;
  }
};

/// e = sqrt(x0) - 1 (x0 >= 0 required; NaN below): steps into x0 < 0 must be rejected.
class SqrtFactor final : public Factor {
 public:
  explicit SqrtFactor(Key key) : Factor({key}, 1) {}
  int evaluate(const double* const* x, int n, double* error,
               double* const* jacobians) const override {
    const double s = std::sqrt(x[0][0]);
    error[0] = 10.0 * (s - 1.0);
    if (jacobians) {
      for (int c = 0; c < n; ++c) jacobians[0][c] = 0.0;
      jacobians[0][0] = 5.0 / s;
    }
    return 1;
  }
};

/// e = exp(x0) - b on a 1-block: a smooth nonlinearity whose Gauss-Newton step from x0 = 0
/// over- or undershoots by an amount set by b, so a test can pick the step's gain ratio.
class ExpFactor final : public Factor {
 public:
  ExpFactor(Key key, double b) : Factor({key}, 1), b_(b) {}
  int evaluate(const double* const* x, int n, double* error,
               double* const* jacobians) const override {
    error[0] = std::exp(x[0][0]) - b_;
    if (jacobians) {
      for (int c = 0; c < n; ++c) jacobians[0][c] = 0.0;
      jacobians[0][0] = std::exp(x[0][0]);
    }
    return 1;
  }

 private:
  double b_;
};

// Dense J and e of the whole problem at its current values, straight from the factors.
inline void denseJacobian(const Problem& problem, Eigen::MatrixXd& J, Eigen::VectorXd& e) {
  const int n = problem.blockDim();
  const Values& v = problem.values();
  std::vector<Eigen::MatrixXd> blocks;
  std::vector<Eigen::VectorXd> errs;
  std::vector<std::vector<int>> slots;
  int total_rows = 0;
  for (FactorId id : problem.factorIds()) {
    const auto f = problem.factor(id);
    const int nk = static_cast<int>(f->keys().size());
    std::vector<const double*> x;
    std::vector<std::vector<double>> jb(nk, std::vector<double>(f->maxRows() * n));
    std::vector<double*> jp;
    std::vector<int> s;
    for (int k = 0; k < nk; ++k) {
      s.push_back(v.slot(f->keys()[k]));
      x.push_back(v.data().data() + s.back() * n);
      jp.push_back(jb[k].data());
    }
    std::vector<double> err(f->maxRows());
    const int rows = f->evaluate(x.data(), n, err.data(), jp.data());
    for (int k = 0; k < nk; ++k) {
      blocks.push_back(
          Eigen::Map<Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>>(
              jb[k].data(), rows, n));
    }
    errs.push_back(Eigen::Map<Eigen::VectorXd>(err.data(), rows));
    slots.push_back(s);
    total_rows += rows;
  }
  J.setZero(total_rows, static_cast<int>(v.size()) * n);
  e.setZero(total_rows);
  int row = 0, b = 0;
  for (std::size_t f = 0; f < errs.size(); ++f) {
    const int rows = static_cast<int>(errs[f].size());
    for (int s : slots[f]) J.block(row, s * n, rows, n) = blocks[b++];
    e.segment(row, rows) = errs[f];
    row += rows;
  }
}

}  // namespace posh::solver::testing
