#include "flexcrank/fe/rod_mesh.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <sstream>
#include <stdexcept>

namespace flexcrank::fe {

const char* to_string(MassModel m) {
  return m == MassModel::consistent ? "consistent" : "lumped";
}
const char* to_string(BoundaryCondition bc) {
  return bc == BoundaryCondition::slider ? "slider" : "pinned";
}

namespace {
// Gauss-Legendre on [0, 1] (nodes 1/2 -+ sqrt(15)/10 and 1/2, weights 5/18,
// 8/18, 5/18), then the element's two ends.
const double kGauss = std::sqrt(15.0) / 10.0;
const std::array<double, 5> kSlopePoints = {0.5 - kGauss, 0.5, 0.5 + kGauss, 0.0, 1.0};
constexpr std::array<double, 3> kGaussWeights = {5.0 / 18.0, 8.0 / 18.0, 5.0 / 18.0};

TimoshenkoElement make_element(const BeamSection& section, double L, int n) {
  if (!(std::isfinite(L) && L > 0)) {
    std::ostringstream os;
    os.precision(17);
    os << "rod mesh: length must be finite and > 0, got " << L;
    throw std::invalid_argument(os.str());
  }
  if (n < 1) {
    throw std::invalid_argument("rod mesh: elements must be >= 1, got " + std::to_string(n));
  }
  return TimoshenkoElement(section, L / n);
}
}  // namespace

RodMesh::RodMesh(const BeamSection& section, double L, int elements)
    : L_(L), n_(elements), element_(make_element(section, L, elements)) {
  for (double xi : kSlopePoints) slope_rows_.push_back(element_.shape(xi).dNv);
}

RodMatrices RodMesh::assemble(MassModel mass, double tip_mass) const {
  if (!(std::isfinite(tip_mass) && tip_mass >= 0)) {
    std::ostringstream os;
    os.precision(17);
    os << "rod mesh: slider mass must be finite and >= 0, got " << tip_mass;
    throw std::invalid_argument(os.str());
  }
  const int N = dofs();
  RodMatrices r;
  for (Eigen::MatrixXd* m : {&r.K, &r.M, &r.Mt, &r.S, &r.G[0], &r.G[1], &r.G[2]}) {
    m->setZero(N, N);
  }
  for (Eigen::VectorXd* f : {&r.f_u, &r.f_v, &r.f_us, &r.f_vs, &r.f_psi}) f->setZero(N);

  const ElementInertia& in = mass == MassModel::consistent ? element_.consistent_inertia() : element_.lumped_inertia();
  for (int e = 0; e < n_; ++e) {
    const int o = 3 * e;  // element dofs are full dofs o .. o+5
    const double s0 = node_position(e);
    r.K.block<6, 6>(o, o) += element_.stiffness();
    r.M.block<6, 6>(o, o) += in.mass;
    r.Mt.block<6, 6>(o, o) += in.translational;
    r.S.block<6, 6>(o, o) += in.skew;
    r.f_u.segment<6>(o) += in.f_u;
    r.f_v.segment<6>(o) += in.f_v;
    r.f_us.segment<6>(o) += s0 * in.f_u + in.g_u;  // s = s0 + x
    r.f_vs.segment<6>(o) += s0 * in.f_v + in.g_v;
    r.f_psi.segment<6>(o) += in.f_psi;
    r.G[0].block<6, 6>(o, o) += element_.geometric_stiffness(1, 0, 0);
    r.G[1].block<6, 6>(o, o) += element_.geometric_stiffness(s0, 1, 0);
    r.G[2].block<6, 6>(o, o) += element_.geometric_stiffness(s0 * s0, 2 * s0, 1);
  }
  // Slider: a point mass at B (s = L), counted once, here.
  if (tip_mass > 0) {
    const int ub = u(n_), vb = v(n_);
    r.M(ub, ub) += tip_mass;
    r.M(vb, vb) += tip_mass;
    r.Mt(ub, ub) += tip_mass;
    r.Mt(vb, vb) += tip_mass;
    r.S(ub, vb) += tip_mass;
    r.S(vb, ub) -= tip_mass;
    r.f_u(ub) += tip_mass;
    r.f_v(vb) += tip_mass;
    r.f_us(ub) += tip_mass * L_;
    r.f_vs(vb) += tip_mass * L_;
  }
  return r;
}

int DofMap::find(const std::string& name) const {
  for (int i = 0; i < size(); ++i) {
    if (names[static_cast<size_t>(i)] == name) return i;
  }
  return -1;
}

RodMesh::Shortening RodMesh::foreshortening(const Eigen::Ref<const Eigen::VectorXd>& q) const {
  Shortening s;
  const double l = element_.length();
  for (int e = 0; e < n_; ++e) {
    const auto qe = q.segment<6>(u(e));
    for (size_t k = 0; k < slope_rows_.size(); ++k) {
      const double slope = slope_rows_[k].dot(qe);
      if (k < kGaussWeights.size()) s.f += 0.5 * kGaussWeights[k] * l * slope * slope;
      s.max_slope = std::max(s.max_slope, std::abs(slope));
    }
  }
  return s;
}

void RodMesh::foreshortening_of_columns(const Eigen::Ref<const Eigen::MatrixXd>& q, Eigen::VectorXd& f,
                                        Eigen::VectorXd& max_slope) const {
  Eigen::Matrix<double, kSlopePoints.size(), 6> rows;
  for (size_t k = 0; k < kSlopePoints.size(); ++k) rows.row(static_cast<Eigen::Index>(k)) = slope_rows_[k];
  Eigen::Matrix<double, 1, kGaussWeights.size()> weights;
  for (size_t k = 0; k < kGaussWeights.size(); ++k) {
    weights(static_cast<Eigen::Index>(k)) = 0.5 * kGaussWeights[k] * element_.length();
  }
  f.setZero(q.cols());
  max_slope.setZero(q.cols());
  thread_local Eigen::Matrix<double, kSlopePoints.size(), Eigen::Dynamic> slope;
  for (int e = 0; e < n_; ++e) {
    slope.noalias() = rows * q.middleRows<6>(u(e));
    f.noalias() += (weights * slope.topRows<kGaussWeights.size()>().array().square().matrix()).transpose();
    max_slope = max_slope.cwiseMax(slope.cwiseAbs().colwise().maxCoeff().transpose());
  }
}

Eigen::VectorXd DofMap::expand(const Eigen::VectorXd& x, int nodal_dofs, double tan_phi) const {
  Eigen::VectorXd q = Eigen::VectorXd::Zero(nodal_dofs);
  for (int i = 0; i < size(); ++i) q(full_index[static_cast<size_t>(i)]) = x(i);
  if (tip_u >= 0) q(tip_v_full) = tan_phi * x(tip_u);
  return q;
}

DofMap make_dof_map(const RodMesh& mesh, BoundaryCondition bc) {
  DofMap map;
  map.bc = bc;
  const int last = mesh.nodes() - 1;
  auto add = [&](int full, const char* sym, int node) {
    map.full_index.push_back(full);
    map.names.push_back(std::string(sym) + "_" + std::to_string(node + 1));
  };
  for (int i = 0; i <= last; ++i) {
    const bool interior = i > 0 && i < last;
    if (interior || (i == last && bc == BoundaryCondition::slider)) {
      if (i == last) map.tip_u = map.size();
      add(RodMesh::u(i), "u", i);
    }
    if (interior) add(RodMesh::v(i), "v", i);
    add(RodMesh::psi(i), "psi", i);
  }
  if (bc == BoundaryCondition::slider) map.tip_v_full = RodMesh::v(last);
  return map;
}

}  // namespace flexcrank::fe
