#include "posh/factors/GpPriorFactor.h"

#include <stdexcept>
#include <string>

namespace posh::factors {

template <int D>
GpPriorFactor<D>::GpPriorFactor(solver::Key key_i, solver::Key key_j, double dt,
                                const gp::SpaceMatrix<D>& Qc, double qc_scale)
    : solver::Factor({key_i, key_j}, 2 * D) {
  if (!(dt > 0.0)) throw std::invalid_argument("GpPriorFactor: dt must be > 0");
  if (!(qc_scale > 0.0)) throw std::invalid_argument("GpPriorFactor: qc_scale must be > 0");
  auto m = std::make_shared<Model>();
  m->dt = dt;
  m->phi = gp::Phi<D>(dt);
  // Q^-1 = L L^T  =>  U = L^T satisfies U^T U = Q^-1, and ||U e||^2 = e^T Q^-1 e.
  const StateMatrix qinv = gp::Qinv<D>(dt, qc_scale * Qc);
  const Eigen::LLT<StateMatrix> llt(qinv);
  if (llt.info() != Eigen::Success)
    throw std::invalid_argument("GpPriorFactor: Qc must be symmetric positive definite");
  m->sqrt_info = llt.matrixL().transpose();
  m->whitened_phi = m->sqrt_info * m->phi;
  model_ = std::move(m);
}

template <int D>
GpPriorFactor<D>::GpPriorFactor(solver::Key key_i, solver::Key key_j,
                                const GpPriorFactor& same_noise)
    : solver::Factor({key_i, key_j}, 2 * D), model_(same_noise.model_) {}

template <int D>
int GpPriorFactor<D>::evaluate(const double* const* x, int block_dim, double* error,
                               double* const* jacobians) const {
  constexpr int N = 2 * D;
  if (block_dim != N)
    throw std::invalid_argument("GpPriorFactor<" + std::to_string(D) + ">: block size " +
                                std::to_string(block_dim) + ", expected " + std::to_string(N));
  const solver::ConstVectorMap<N> xi(x[0]);
  const solver::ConstVectorMap<N> xj(x[1]);
  const Model& m = *model_;
  solver::VectorMap<N>(error).noalias() = m.whitened_phi * xi - m.sqrt_info * xj;
  if (jacobians) {
    solver::JacobianMap<N, N> J_i(jacobians[0]);
    solver::JacobianMap<N, N> J_j(jacobians[1]);
    J_i = m.whitened_phi;
    J_j = -m.sqrt_info;
  }
  return N;
}

template class GpPriorFactor<2>;
template class GpPriorFactor<3>;

}  // namespace posh::factors
