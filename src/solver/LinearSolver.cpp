#include "posh/solver/LinearSolver.h"

#include <stdexcept>

#include "posh/solver/BlockCholeskySolver.h"
#include "posh/solver/CholmodSolver.h"
#include "posh/solver/EigenLdltSolver.h"

namespace posh::solver {

std::vector<std::string> linearSolverNames() {
  return {"block_cholesky", "cholmod", "cholmod_supernodal", "eigen_ldlt"};
}

std::string defaultLinearSolverName() {
  return "block_cholesky";
}

std::unique_ptr<LinearSolver> makeLinearSolver(const std::string& name) {
  if (name == "block_cholesky") return std::make_unique<BlockCholeskySolver>();
  if (name == "cholmod") return std::make_unique<CholmodSolver>(CholmodSolver::Mode::Simplicial);
  if (name == "cholmod_supernodal")
    return std::make_unique<CholmodSolver>(CholmodSolver::Mode::Supernodal);
  if (name == "eigen_ldlt") return std::make_unique<EigenLdltSolver>();
  std::string valid;
  for (const auto& n : linearSolverNames()) valid += (valid.empty() ? "" : ", ") + n;
  throw std::invalid_argument("unknown linear solver '" + name + "'; valid: " + valid);
}

}  // namespace posh::solver
