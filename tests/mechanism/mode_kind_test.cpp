// classify_mode against the closed forms of the pinned-pinned rod at rest:
// its first mode bends (pi^2/L^2 sqrt(EI / rho A) ~ 724 rad/s), and the mode
// at the fixed-fixed bar's first axial frequency pi/L sqrt(E / rho)
// (~6.4e4 rad/s) stretches it.
#include <cmath>

#include <gtest/gtest.h>

#include "flexcrank/mechanism/periodic_model.h"

namespace flexcrank::mechanism {
namespace {

TEST(ModeKind, BendingFirstAxialAtTheBarFrequency) {
  const double E = 2.0684e11, rho = 7747.96, L = 0.254;
  const fe::BeamSection section(E, 0.3, 0.85, rho, 1.6129e-4, 1.35492e-10);
  PeriodicModelOptions o;
  o.bc = fe::BoundaryCondition::pinned;
  const PeriodicModel m(fe::RodMesh(section, L, 16), SliderCrankKinematics(0.2 * L, L), o);
  Eigen::MatrixXd shapes;
  const Eigen::VectorXd w = m.natural_frequencies(&shapes);
  EXPECT_EQ(classify_mode(m, shapes.col(0)), ModeKind::bending);
  const double axial = M_PI / L * std::sqrt(E / rho);
  int near = 0;
  for (int i = 0; i < w.size(); ++i) {
    // 16 consistent elements put the first axial frequency within 0.2% (the
    // error of linear elements falls like (pi / n)^2 / 12); bending modes
    // are at least 5% away from it here.
    if (std::abs(w(i) / axial - 1) < 0.02) {
      ++near;
      EXPECT_EQ(classify_mode(m, shapes.col(i)), ModeKind::axial) << "mode " << i + 1 << " at " << w(i);
    }
  }
  EXPECT_EQ(near, 1);
  EXPECT_STREQ(to_string(ModeKind::axial), "axial");
}

}  // namespace
}  // namespace flexcrank::mechanism
