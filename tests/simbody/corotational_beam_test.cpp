// The corotational Timoshenko beam of node bodies (issue 6, first part):
// rigid motions carry no strain, energy is rotation invariant, and a beam
// spinning about its end keeps its shape while stretching by the
// centrifugal load.
#include <cmath>
#include <cstdio>

#include <gtest/gtest.h>

#include "flexcrank/simbody/corotational_beam.h"

namespace flexcrank::simbody {
namespace {

using namespace SimTK;

// The seed's strip (MODEL.md): steel, 2 in x 1/8 in.
fe::BeamSection strip() { return fe::BeamSection(2.0684e11, 0.3, 0.85, 7747.96, 1.6129e-4, 1.35492e-10); }

struct Rig {
  MultibodySystem system;
  SimbodyMatterSubsystem matter{system};
  GeneralForceSubsystem forces{system};
  CorotationalBeam beam;
  explicit Rig(int n, double beta = 0)
      : beam(matter, forces, strip(), 0.254, n, matter.Ground(), Vec3(0), BeamAttachment::pin, 0.0, beta) {
    system.realizeTopology();
  }
};

TEST(CorotationalBeam, RigidMotionsCarryNoStrain) {
  // Undeformed at 0 and rotated rigidly by 90 degrees (and 217): strain
  // energy zero to rounding (d ~ 1e-17 -> U ~ EA 1e-34 l), resultants too.
  Rig rig(6);
  for (double angle : {0.0, Pi / 2, 217 * Pi / 180}) {
    State s = rig.system.getDefaultState();
    rig.beam.node(0).setOneQ(s, 0, angle);
    rig.beam.node(0).setOneU(s, 0, 3.0);  // spinning, too: rates are rigid
    rig.beam.set_rigid(s);
    EXPECT_LT(rig.beam.strain_energy(s), 1e-20) << angle;
    for (const CorotationalBeam::Resultants& r : rig.beam.resultants(s)) {
      EXPECT_LT(std::abs(r.N), 1e-6);
      EXPECT_LT(std::abs(r.M_a) + std::abs(r.M_b), 1e-9);
    }
  }
}

TEST(CorotationalBeam, StrainEnergyIsRotationInvariant) {
  // A bent and stretched beam (nodal offsets ~1e-3 L) turned rigidly as a
  // whole about node 0 by 90 degrees and by 33: the same energy to 1e-12.
  Rig rig(5);
  State s = rig.system.getDefaultState();
  rig.beam.set_rigid(s);
  std::vector<Vec3> pose;  // (angle, x, y) of nodes 1..n
  for (int i = 1; i < rig.beam.nodes(); ++i) {
    const MobilizedBody& b = rig.beam.node(i);
    pose.emplace_back(b.getOneQ(s, 0) + 0.01 * std::sin(i), b.getOneQ(s, 1) * (1 + 1e-4),
                      2e-4 * std::sin(1.3 * i));
  }
  double reference = 0;
  for (double turn : {0.0, Pi / 2, 33 * Pi / 180}) {
    State t = rig.system.getDefaultState();
    rig.beam.node(0).setOneQ(t, 0, 0.02 + turn);
    for (int i = 1; i < rig.beam.nodes(); ++i) {
      const Vec3& p = pose[static_cast<size_t>(i - 1)];
      const MobilizedBody& b = rig.beam.node(i);
      b.setOneQ(t, 0, p[0] + turn);
      b.setOneQ(t, 1, std::cos(turn) * p[1] - std::sin(turn) * p[2]);
      b.setOneQ(t, 2, std::sin(turn) * p[1] + std::cos(turn) * p[2]);
    }
    rig.system.realize(t, Stage::Position);
    const double U = rig.beam.strain_energy(t);
    if (turn == 0.0) reference = U;
    std::printf("turned %.0f deg: strain energy %.15g J\n", turn * 180 / Pi, U);
    EXPECT_GT(U, 1e-3);
    EXPECT_NEAR(U, reference, 1e-12 * reference);
  }
}

TEST(CorotationalBeam, SpinningBeamKeepsItsShapeAndStretches) {
  // Pinned at the origin, spinning at 200 rad/s from the undeformed state,
  // no gravity, beta = 1e-4 s (the axial modes settle within the first
  // revolution). After two revolutions the tip's elongation is the
  // centrifugal stretch of the lumped masses, sum_k N_k l / EA with
  // N_k = w^2 sum_{j > k} m_j s_j (second-order terms ~ strain 3e-5,
  // so 1e-3), and the beam stays straight: section rotations and the tip's
  // offset from the line through node 0 and the spin angle far below the
  // stretch (the Coriolis force of the settling axial motion is all that
  // bends it).
  const int n = 8;
  const double w = 200, L = 0.254;
  Rig rig(n, 1e-4);
  State s = rig.system.getDefaultState();
  rig.beam.node(0).setOneU(s, 0, w);
  rig.beam.set_rigid(s);
  CPodesIntegrator integ(rig.system, CPodes::BDF, CPodes::Newton);
  integ.setAccuracy(1e-9);
  integ.setInternalStepLimit(1000000);
  TimeStepper ts(rig.system, integ);
  ts.initialize(s);
  ts.stepTo(4 * Pi / w);
  const State& e = integ.getState();
  const fe::BeamSection sec = strip();
  const double l = L / n;
  double expected = 0;
  for (int k = 0; k < n; ++k) {
    double N = 0;
    for (int j = k + 1; j <= n; ++j) N += w * w * (j == n ? 0.5 : 1.0) * sec.rhoA() * l * (j * l);
    expected += N * l / (sec.E() * sec.A());
  }
  const Vec3 tip = rig.beam.node(n).getBodyOriginLocation(e);
  const double radius = std::sqrt(tip[0] * tip[0] + tip[1] * tip[1]);
  const double spin = rig.beam.node(0).getOneQ(e, 0);
  const double offset = -std::sin(spin) * tip[0] + std::cos(spin) * tip[1];
  double psi = 0;
  for (int k = 0; k < n; ++k) {
    const Vec3 d = rig.beam.deformation(e, k);
    psi = std::max({psi, std::abs(d[1]), std::abs(d[2])});
  }
  std::printf("elongation %.6e m (lumped static %.6e), tip offset %.3e m, max |psi| %.3e rad, spin %.4f rad\n",
              radius - L, expected, offset, psi, spin);
  EXPECT_NEAR(radius - L, expected, 1e-3 * expected);
  EXPECT_LT(std::abs(offset), 1e-2 * expected);
  EXPECT_LT(psi, 1e-2 * expected / L);
}

}  // namespace
}  // namespace flexcrank::simbody
