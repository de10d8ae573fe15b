// RodMesh and DofMap: node positions, the independent dofs of each end
// condition and their names, and expand's slider condition.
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
