#include "posh/solver/CholmodSolver.h"

#include <Eigen/CholmodSupport>

namespace posh::solver {

namespace {
using SimplicialLLT = Eigen::CholmodSimplicialLLT<Eigen::SparseMatrix<double>, Eigen::Upper>;
using SupernodalLLT = Eigen::CholmodSupernodalLLT<Eigen::SparseMatrix<double>, Eigen::Upper>;

// Force AMD only and silence CHOLMOD's warnings ("not positive definite" is routine in LM).
void configure(cholmod_common& c) {
  c.nmethods = 1;
  c.method[0].ordering = CHOLMOD_AMD;
  c.postorder = 1;
  c.print = 0;
  c.error_handler = nullptr;
}
}  // namespace

struct CholmodSolver::Impl {
  SimplicialLLT simplicial;
  SupernodalLLT supernodal;
  bool factorized = false;
};

CholmodSolver::CholmodSolver(Mode mode) : mode_(mode), impl_(std::make_unique<Impl>()) {
  configure(impl_->simplicial.cholmod());
  configure(impl_->supernodal.cholmod());
}

CholmodSolver::~CholmodSolver() = default;

std::string CholmodSolver::name() const {
  return mode_ == Mode::Simplicial ? "cholmod" : "cholmod_supernodal";
}

void CholmodSolver::analyzePattern(const Eigen::SparseMatrix<double>& upper, int /*block_dim*/) {
  impl_->factorized = false;
  if (mode_ == Mode::Simplicial)
    impl_->simplicial.analyzePattern(upper);
  else
    impl_->supernodal.analyzePattern(upper);
}

bool CholmodSolver::factorize(const Eigen::SparseMatrix<double>& upper) {
  // CHOLMOD's LL^T lets NaN through (NaN <= 0 is false); O(nnz) is cheap next to the factorisation.
  impl_->factorized = false;
  if (!Eigen::Map<const Eigen::VectorXd>(upper.valuePtr(), upper.nonZeros()).allFinite())
    return false;
  if (mode_ == Mode::Simplicial) {
    impl_->simplicial.factorize(upper);
    impl_->factorized = impl_->simplicial.info() == Eigen::Success;
  } else {
    impl_->supernodal.factorize(upper);
    impl_->factorized = impl_->supernodal.info() == Eigen::Success;
  }
  return impl_->factorized;
}

bool CholmodSolver::solve(const Eigen::VectorXd& b, Eigen::VectorXd& x) {
  if (!impl_->factorized) return false;
  if (mode_ == Mode::Simplicial) {
    x = impl_->simplicial.solve(b);
    return impl_->simplicial.info() == Eigen::Success && x.allFinite();
  }
  x = impl_->supernodal.solve(b);
  return impl_->supernodal.info() == Eigen::Success && x.allFinite();
}

}  // namespace posh::solver
