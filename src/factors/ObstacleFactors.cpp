#include "posh/factors/ObstacleFactors.h"

namespace posh::factors {

template int detail::writeHinge<2>(const ObstacleQuery&, const Eigen::Vector3d&, double, int, int,
                                   double*, double*, double*, const gp::StateMatrix<2>*,
                                   const gp::StateMatrix<2>*);
template int detail::writeHinge<3>(const ObstacleQuery&, const Eigen::Vector3d&, double, int, int,
                                   double*, double*, double*, const gp::StateMatrix<3>*,
                                   const gp::StateMatrix<3>*);
template class ObstacleFactor<2>;
template class ObstacleFactor<3>;
template class InterpolatedObstacleFactor<2>;
template class InterpolatedObstacleFactor<3>;

}  // namespace posh::factors
