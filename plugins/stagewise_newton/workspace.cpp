// stagewise_newton's workspace: every buffer of an iteration, sized for one problem shape.
#include <algorithm>

#include "stagewise_newton.hpp"

namespace osprey::stagewise_newton {

void Workspace::resize(int horizon, int nx, int ndx, int nu) {
  horizon_ = horizon;
  nx_ = nx;
  ndx_ = ndx;
  nu_ = nu;
  const auto n = at(horizon);
  const int nz = ndx + nu;
  for (Trajectory* t : {&current, &candidate}) {
    t->x.assign(n + 1, Eigen::VectorXd::Zero(nx));
    t->u.assign(n, Eigen::VectorXd::Zero(nu));
  }
  F.assign(n, Eigen::MatrixXd::Zero(ndx, nz));
  l.assign(n + 1, Eigen::VectorXd::Zero(nz));
  L.assign(n + 1, Eigen::MatrixXd::Zero(nz, nz));
  k.assign(n, Eigen::VectorXd::Zero(nu));
  K.assign(n, Eigen::MatrixXd::Zero(nu, ndx));
  for (Eigen::VectorXd* v : {&Vx, &dx}) v->setZero(ndx);
  for (Eigen::VectorXd* v : {&lower, &upper, &work_u, &terminal_u}) v->setZero(nu);
  q.setZero(nz);
  Vxx.setZero(ndx, ndx);
  VF.setZero(ndx, nz);
  Q.setZero(nz, nz);
  for (Eigen::MatrixXd* m : {&Quu, &Quu_regularized}) m->setZero(nu, nu);
  GK.setZero(nu, ndx);
  scratch.setZero(std::max(kernels::scratch_size(nz, ndx), kernels::scratch_size(ndx, nu)), 1);
  qp.resize(nu, ndx);
}

}  // namespace osprey::stagewise_newton
