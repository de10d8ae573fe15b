// RodMesh and DofMap: node positions, the independent dofs of each end
// condition and their names, and expand's slider condition.
#include <cmath>

#include <gtest/gtest.h>

#include "flexcrank/fe/rod_mesh.h"

namespace flexcrank::fe {
namespace {

const BeamSection kSection(2.0684e11, 0.3, 0.85, 7747.96, 1.6129e-4, 1.35492e-10);

TEST(RodMesh, NodesAndDofs) {
  const RodMesh mesh(kSection, 0.254, 4);
  EXPECT_EQ(mesh.nodes(), 5);
  EXPECT_EQ(mesh.dofs(), 15);
  EXPECT_DOUBLE_EQ(mesh.node_position(2), 0.127);
  EXPECT_EQ(RodMesh::u(2), 6);
  EXPECT_EQ(RodMesh::v(2), 7);
  EXPECT_EQ(RodMesh::psi(2), 8);
}

// The cantilever under a tip load P (clamped at s = 0): the Timoshenko
// static solution v = P s^2 (3L - s) / (6 EI) + P s / (kappa G A),
// psi = P s (2L - s) / (2 EI), which the element's interpolation reproduces
// exactly. Its slope v' = P / (kappa G A) + P L s / EI - P s^2 / (2 EI) is a
// quadratic, so f = int v'^2 / 2 has a closed form, and 3-point Gauss per
// element gets it to rounding at any element count.
TEST(RodMesh, ForeshorteningIsExactForTheTimoshenkoCantilever) {
  const double L = 0.254, P = 3.0, EI = kSection.E() * kSection.I();
  const double c0 = P / (kSection.kappa() * kSection.G() * kSection.A()), c1 = P * L / EI, c2 = -P / (2 * EI);
  const double exact = 0.5 * (c0 * c0 * L + c0 * c1 * L * L + (2 * c0 * c2 + c1 * c1) * std::pow(L, 3) / 3 +
                              c1 * c2 * std::pow(L, 4) / 2 + c2 * c2 * std::pow(L, 5) / 5);
  const double max_slope = c0 + c1 * L + c2 * L * L;  // at the tip
  for (int n : {1, 3, 8}) {
    const RodMesh mesh(kSection, L, n);
    Eigen::VectorXd q = Eigen::VectorXd::Zero(mesh.dofs());
    for (int i = 0; i < mesh.nodes(); ++i) {
      const double s = mesh.node_position(i);
      q(RodMesh::v(i)) = P * s * s * (3 * L - s) / (6 * EI) + c0 * s;
      q(RodMesh::psi(i)) = P * s * (2 * L - s) / (2 * EI);
    }
    const RodMesh::Shortening f = mesh.foreshortening(q);
    EXPECT_NEAR(f.f, exact, 1e-13 * exact) << n;  // rounding of a sum of ~10 n terms
    EXPECT_NEAR(f.max_slope, max_slope, 1e-13 * max_slope) << n;
  }
  // The axial dofs and a rigid translation do not shorten the rod.
  const RodMesh mesh(kSection, L, 2);
  Eigen::VectorXd q = Eigen::VectorXd::Zero(mesh.dofs());
  for (int i = 0; i < mesh.nodes(); ++i) {
    q(RodMesh::u(i)) = 1e-3 * i;
    q(RodMesh::v(i)) = 2e-3;
  }
  EXPECT_EQ(mesh.foreshortening(q).f, 0.0);
}

// The batched form (what a sampled period uses) gives each column's
// shortening and largest slope: the same sums in another order, so equal
// to rounding (1e-14 relative; the terms are all of one sign).
TEST(RodMesh, ForeshorteningOfColumnsMatchesEachColumn) {
  const RodMesh mesh(kSection, 0.254, 5);
  const Eigen::MatrixXd q = 1e-3 * Eigen::MatrixXd::Random(mesh.dofs(), 7);
  Eigen::VectorXd f, slope;
  mesh.foreshortening_of_columns(q, f, slope);
  ASSERT_EQ(f.size(), 7);
  ASSERT_EQ(slope.size(), 7);
  for (Eigen::Index i = 0; i < q.cols(); ++i) {
    const RodMesh::Shortening one = mesh.foreshortening(q.col(i));
    EXPECT_NEAR(f(i), one.f, 1e-14 * one.f) << i;
    EXPECT_DOUBLE_EQ(slope(i), one.max_slope) << i;
  }
}

TEST(DofMap, IndependentDofsOfEachEnd) {
  const RodMesh mesh(kSection, 0.254, 2);
  // Slider: u_1 = v_1 = 0 and v_3 = tan(phi) u_3 dependent.
  const DofMap s = make_dof_map(mesh, BoundaryCondition::slider);
  EXPECT_EQ(s.names, (std::vector<std::string>{"psi_1", "u_2", "v_2", "psi_2", "u_3", "psi_3"}));
  EXPECT_EQ(s.full_index, (std::vector<int>{2, 3, 4, 5, 6, 8}));
  EXPECT_EQ(s.tip_u, 4);
  EXPECT_EQ(s.tip_v_full, 7);
  EXPECT_EQ(s.find("u_3"), 4);
  EXPECT_EQ(s.find("v_3"), -1);
  // Pinned: u_3 = v_3 = 0 too.
  const DofMap p = make_dof_map(mesh, BoundaryCondition::pinned);
  EXPECT_EQ(p.names, (std::vector<std::string>{"psi_1", "u_2", "v_2", "psi_2", "psi_3"}));
  EXPECT_EQ(p.tip_u, -1);
}

TEST(DofMap, ExpandPutsTheSliderConditionOnTheLastNode) {
  const RodMesh mesh(kSection, 0.254, 2);
  const DofMap s = make_dof_map(mesh, BoundaryCondition::slider);
  Eigen::VectorXd x(6);
  x << 1, 2, 3, 4, 5, 6;
  const Eigen::VectorXd q = s.expand(x, mesh.dofs(), 0.5);
  Eigen::VectorXd expected(9);
  expected << 0, 0, 1, 2, 3, 4, 5, 2.5, 6;  // v_3 = tan(phi) u_3
  EXPECT_EQ(q, expected);
  const DofMap p = make_dof_map(mesh, BoundaryCondition::pinned);
  Eigen::VectorXd y(5);
  y << 1, 2, 3, 4, 5;
  Eigen::VectorXd pinned(9);
  pinned << 0, 0, 1, 2, 3, 4, 0, 0, 5;
  EXPECT_EQ(p.expand(y, mesh.dofs(), 0.5), pinned);
}

}  // namespace
}  // namespace flexcrank::fe
