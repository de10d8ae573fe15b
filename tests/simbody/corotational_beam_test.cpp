// The corotational Timoshenko beam of node bodies:
// rigid motions carry no strain, energy is rotation invariant, and a beam
// spinning about its end keeps its shape while stretching by the
// centrifugal load.
#include <cmath>
#include <cstdio>
#include <optional>
#include <vector>

#include <Eigen/Eigenvalues>

#include <gtest/gtest.h>

#include "flexcrank/fe/rod_mesh.h"
#include "flexcrank/simbody/corotational_beam.h"

namespace flexcrank::simbody {
namespace {

using namespace SimTK;

// The seed's strip (docs/model.md): steel, 2 in x 1/8 in.
fe::BeamSection strip() {
  return fe::BeamSection(2.0684e11, 0.3, 0.85, 7747.96, 1.6129e-4, 1.35492e-10);
}

struct Rig {
  MultibodySystem system;
  SimbodyMatterSubsystem matter{system};
  GeneralForceSubsystem forces{system};
  CorotationalBeam beam;
  // The 2-node lumped element unless asked: several closed forms below
  // are written for its masses.
  explicit Rig(int n, double beta = 0, fe::CorotationalElementKind kind = fe::CorotationalElementKind::two_node_lumped)
      : beam(matter, forces, strip(), 0.254, n, matter.Ground(), Vec3(0), BeamAttachment::pin, 0.0, beta, kind) {
    system.realizeTopology();
  }
};

TEST(CorotationalBeam, RigidMotionsCarryNoStrain) {
  // Undeformed at 0 and rotated rigidly by 90 degrees (and 217): strain
  // energy zero to rounding (d ~ 1e-17 -> U ~ EA 1e-34 l), resultants too;
  // both elements.
  for (fe::CorotationalElementKind kind :
       {fe::CorotationalElementKind::two_node_lumped, fe::CorotationalElementKind::three_node_lobatto}) {
    Rig rig(6, 0, kind);
    for (double angle : {0.0, Pi / 2, 217 * Pi / 180}) {
      State s = rig.system.getDefaultState();
      rig.beam.node(0).setOneQ(s, 0, angle);
      rig.beam.node(0).setOneU(s, 0, 3.0);  // spinning, too: rates are rigid
      rig.beam.set_rigid(s);
      EXPECT_LT(rig.beam.strain_energy(s), 1e-20) << angle;
      // node_state: the last node L along the tangent, moving rigidly (w x r).
      const CorotationalBeam::NodeState tip = rig.beam.node_state(s, rig.beam.nodes() - 1);
      EXPECT_NEAR(tip.position[0], 0.254 * std::cos(angle), 1e-15);
      EXPECT_NEAR(tip.position[1], 0.254 * std::sin(angle), 1e-15);
      EXPECT_NEAR(tip.velocity[0], -3.0 * 0.254 * std::sin(angle), 1e-14);
      EXPECT_NEAR(std::remainder(tip.angle - angle, 2 * Pi), 0.0, 1e-15);
      EXPECT_NEAR(tip.angular_velocity, 3.0, 1e-15);
      for (const CorotationalBeam::Resultants& r : rig.beam.resultants(s)) {
        EXPECT_LT(std::abs(r.N), 1e-6);
        EXPECT_LT(std::abs(r.M_a) + std::abs(r.M_b), 1e-9);
      }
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
    pose.emplace_back(b.getOneQ(s, 0) + 0.01 * std::sin(i), b.getOneQ(s, 1) * (1 + 1e-4), 2e-4 * std::sin(1.3 * i));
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

namespace flexcrank::simbody {
namespace {

// The first bending frequency of a pinned-pinned beam under tension P, from
// the linearised corotational node forces (central differences of the
// beam's forces about the straight, stretched equilibrium) with the lumped
// node masses: transverse y and rotations, axial dofs left out (decoupled
// at first order).
double corotational_bending_frequency(int n, double P) {
  Rig rig(n);
  const fe::BeamSection sec = strip();
  const double L = 0.254, l = L / n, stretch = 1 + P / (sec.E() * sec.A());
  State s = rig.system.getDefaultState();
  for (int i = 1; i <= n; ++i) rig.beam.node(i).setOneQ(s, 1, i * l * stretch);  // Planar q = (angle, x, y)
  // Coordinates: theta_0; theta_i, y_i (i = 1..n-1); theta_n.
  struct Dof {
    int node, q;
  };
  std::vector<Dof> dofs = {{0, 0}};
  for (int i = 1; i < n; ++i) {
    dofs.push_back({i, 0});
    dofs.push_back({i, 2});
  }
  dofs.push_back({n, 0});
  const int N = static_cast<int>(dofs.size());
  auto generalized = [&](State& st) {
    rig.system.realize(st, Stage::Velocity);
    Vector_<SpatialVec> bf(rig.matter.getNumBodies(), SpatialVec(Vec3(0), Vec3(0)));
    Vector_<Vec3> pf(rig.matter.getNumParticles(), Vec3(0));
    Vector mf(st.getNU(), 0.0);
    rig.beam.force().calcForceContribution(st, bf, pf, mf);
    ::Eigen::VectorXd Q(N);
    for (int k = 0; k < N; ++k) {
      const SpatialVec& F = bf[rig.beam.node(dofs[static_cast<size_t>(k)].node).getMobilizedBodyIndex()];
      Q(k) = dofs[static_cast<size_t>(k)].q == 0 ? F[0][2] : F[1][1];
    }
    return Q;
  };
  ::Eigen::MatrixXd K(N, N), M = ::Eigen::MatrixXd::Zero(N, N);
  for (int k = 0; k < N; ++k) {
    const Dof d = dofs[static_cast<size_t>(k)];
    const double h = d.q == 0 ? 1e-7 : 1e-7 * l;
    State sp = s, sm = s;
    rig.beam.node(d.node).setOneQ(sp, d.q, rig.beam.node(d.node).getOneQ(s, d.q) + h);
    rig.beam.node(d.node).setOneQ(sm, d.q, rig.beam.node(d.node).getOneQ(s, d.q) - h);
    K.col(k) = -(generalized(sp) - generalized(sm)) / (2 * h);
    rig.system.realize(s, Stage::Position);
    const double share = (d.node == 0 || d.node == n) ? 0.5 : 1.0;
    M(k, k) = d.q == 0 ? share * sec.rhoI() * l : share * sec.rhoA() * l;
  }
  const ::Eigen::MatrixXd Ks = 0.5 * (K + K.transpose());
  ::Eigen::GeneralizedSelfAdjointEigenSolver<::Eigen::MatrixXd> es(Ks, M);
  return std::sqrt(es.eigenvalues()(0));
}

// The same from the prescribed-frame model's matrices: K + P G (consistent
// geometric stiffness, docs/model.md) with the lumped mass, dofs v and psi.
double consistent_bending_frequency(int n, double P) {
  const fe::RodMesh mesh(strip(), 0.254, n);
  const fe::RodMatrices rod = mesh.assemble(fe::MassModel::lumped, 0);
  std::vector<int> keep;
  for (int i = 0; i <= n; ++i) {
    if (i > 0 && i < n) keep.push_back(fe::RodMesh::v(i));
    keep.push_back(fe::RodMesh::psi(i));
  }
  const int N = static_cast<int>(keep.size());
  ::Eigen::MatrixXd K(N, N), M(N, N);
  for (int a = 0; a < N; ++a) {
    for (int b = 0; b < N; ++b) {
      K(a, b) = rod.K(keep[size_t(a)], keep[size_t(b)]) + P * rod.G[0](keep[size_t(a)], keep[size_t(b)]);
      M(a, b) = rod.M(keep[size_t(a)], keep[size_t(b)]);
    }
  }
  ::Eigen::GeneralizedSelfAdjointEigenSolver<::Eigen::MatrixXd> es(K, M);
  return std::sqrt(es.eigenvalues()(0));
}

TEST(CorotationalBeam, ReproducesTheAxialForceStiffeningAsElementsAreRefined) {
  // geometric stiffness is not an option of the corotational beam
  // but a consequence of its rotating chords. Pinned-pinned under tension
  // P = pi^2 EI / L^2 (the Euler load): the first bending frequency rises
  // by sqrt(1 + P L^2 / (pi^2 EI)) = sqrt(2) (Euler-Bernoulli; the ratio
  // cancels most of the lumped mesh's own error). The chords act like a
  // string between the nodes, whose stiffening converges like l^2: measured
  // below, the error of the ratio must fall by ~4 per halving of l
  // (measured 4.5e-2, 1.3e-2, 3.2e-3, 8e-4 for n = 2 .. 16). The
  // prescribed-frame model's consistent geometric stiffness (cubic shape
  // functions) is printed alongside; the two converge to the same limit.
  const fe::BeamSection sec = strip();
  const double L = 0.254, P = Pi * Pi * sec.E() * sec.I() / (L * L), exact = std::sqrt(2.0);
  double previous = INFINITY;
  for (int n : {2, 4, 8, 16}) {
    const double ratio = corotational_bending_frequency(n, P) / corotational_bending_frequency(n, 0);
    const double err = std::abs(ratio / exact - 1);
    const double consistent = consistent_bending_frequency(n, P) / consistent_bending_frequency(n, 0);
    std::printf(
        "n = %2d: frequency ratio under the Euler load %.8f (exact %.8f): error %.3g; consistent K_G %.8f "
        "(error %.3g)\n",
        n, ratio, exact, err, consistent, std::abs(consistent / exact - 1));
    if (n > 2) {
      EXPECT_LT(err, previous / 3) << n;
    }
    previous = err;
  }
  EXPECT_LT(previous, 2e-3);
}

}  // namespace
}  // namespace flexcrank::simbody

namespace flexcrank::simbody {
namespace {

// Midspan deflection under its own weight, both ends attached to Ground by
// attach_end's point on a line (a roller: no membrane tension) or weld,
// settled by the beam's damping. With `mobilized` the roller is the tip's
// mobilizer on the line (TipLine) instead of attach_end's constraint.
double midspan_sag(EndAttachment kind, int n, fe::CorotationalElementKind element, bool mobilized = false) {
  MultibodySystem system;
  SimbodyMatterSubsystem matter(system);
  GeneralForceSubsystem forces(system);
  Force::Gravity(forces, matter, -YAxis, 9.81);
  const double L = 0.254;
  std::optional<TipLine> line;
  if (mobilized) line = TipLine{Vec3(L, 0, 0), 0.0};
  CorotationalBeam beam(matter, forces, strip(), L, n, matter.Ground(), Vec3(0),
                        kind == EndAttachment::weld ? BeamAttachment::weld : BeamAttachment::pin, 0.0, 2e-3, element,
                        0.0, 0.0, line);
  if (!mobilized) {
    EXPECT_EQ(beam.attach_end(matter.updGround(), Vec3(L, 0, 0), kind), kind == EndAttachment::weld  ? 3
                                                                        : kind == EndAttachment::pin ? 2
                                                                                                     : 1);
  }
  system.realizeTopology();
  State s = system.getDefaultState();
  beam.set_rigid(s);
  CPodesIntegrator integ(system, CPodes::BDF, CPodes::Newton);
  // At accuracy 1e-8 CPodes fails its error test on the welded 3-node beam
  // of 4 elements (not at 2 or 8, nor at 1e-7): 1e-7 settles to 1e-7.
  integ.setAccuracy(1e-7);
  integ.setConstraintTolerance(1e-10);
  integ.setInternalStepLimit(1000000);
  TimeStepper ts(system, integ);
  ts.initialize(s);
  ts.stepTo(0.1);  // ~ 50 decay times of the first mode (beta = 2e-3 s)
  return -beam.deflection_from_chord(integ.getState(), L / 2);
}

TEST(CorotationalBeam, EndAttachmentsGiveTheBeamDeflections) {
  // attach_end: simply supported (pin, roller) and clamped (weld, weld) under
  // the beam's own weight q = rhoA g: Timoshenko midspan sag, bending
  // 5 q L^4 / (384 EI) or q L^4 / (384 EI) plus shear q L^2 / (8 kappa G A).
  // The node loads are a quadrature of the distributed load against the
  // midspan's Green's function (cubic on each half; the exact elements are
  // nodally exact under point loads): the 2-node element's trapezoid errs by
  // -q h^2 L^2 / (96 EI) when pinned (its f'(0) != 0) and not at all when
  // clamped (f'(0) = f'(L/2) = 0); the 3-node element's Simpson rule is
  // exact for cubics. What is left: clamped, the membrane tension of the
  // immovable ends, N / P_E ~ 1.5e-6 (measured -1.5e-6 for both elements);
  // settling and CPodes' error (1e-7 relative): asserted 1e-5. (CPodes
  // needs a constraint tolerance of 1e-10 here: at 1e-12 it fails its step
  // on the clamped beam.)
  const fe::BeamSection sec = strip();
  const double L = 0.254, q = sec.rhoA() * 9.81, EI = sec.E() * sec.I();
  const double shear = q * L * L / (8 * sec.kappa() * sec.G() * sec.A());
  for (EndAttachment kind : {EndAttachment::point_on_line, EndAttachment::weld}) {
    const bool pinned = kind == EndAttachment::point_on_line;
    const double exact = (pinned ? 5.0 : 1.0) * q * std::pow(L, 4) / (384 * EI) + shear;
    const int n = 8;
    const double h = L / n, trapezoid = pinned ? -q * h * h * L * L / (96 * EI) : 0;
    const double lumped = midspan_sag(kind, n, fe::CorotationalElementKind::two_node_lumped);
    const double lobatto = midspan_sag(kind, 4, fe::CorotationalElementKind::three_node_lobatto);
    std::printf(
        "%s ends: midspan sag %.6g m (exact %.6g): 2-node, 8 elements %.3g off (closed form %.3g); 3-node, 4 "
        "elements %.3g off\n",
        pinned ? "pinned" : "welded", exact, exact, lumped / exact - 1, trapezoid / exact, lobatto / exact - 1);
    EXPECT_NEAR(lumped, exact + trapezoid, 1e-5 * exact);
    EXPECT_NEAR(lobatto, exact, 1e-5 * exact);
  }
}

TEST(CorotationalBeam, TipOnALineIsTheRollerWithoutAConstraint) {
  // The roller as the tip's mobilizer (TipLine) is the same mechanics as
  // attach_end's point-in-plane constraint: the same sag to the settling's
  // and CPodes' error (1e-7 relative, as above; asserted 1e-6).
  const double constrained = midspan_sag(EndAttachment::point_on_line, 8, fe::CorotationalElementKind::two_node_lumped);
  const double mobilized =
      midspan_sag(EndAttachment::point_on_line, 8, fe::CorotationalElementKind::two_node_lumped, true);
  std::printf("roller end: midspan sag %.9g m constrained, %.9g m mobilized\n", constrained, mobilized);
  EXPECT_NEAR(mobilized, constrained, 1e-6 * constrained);
}

TEST(CorotationalBeam, TipOnALineTakesItsStateInGround) {
  // set_node_state on the tip's two coordinates (the line through (0.3, 0.1)
  // at 30 degrees): a state on the line reads back to rounding, whatever
  // the angle; off the line only the normal offset and rate are dropped.
  MultibodySystem system;
  SimbodyMatterSubsystem matter(system);
  GeneralForceSubsystem forces(system);
  const double a = M_PI / 6;
  const Vec3 P(0.3, 0.1, 0);
  CorotationalBeam beam(matter, forces, strip(), 0.254, 2, matter.Ground(), Vec3(0), BeamAttachment::pin, 0.0, 0,
                        fe::CorotationalElementKind::two_node_lumped, 0.0, 0.0, TipLine{P, a});
  system.realizeTopology();
  State s = system.getDefaultState();
  EXPECT_EQ(beam.last_node().getNumQ(s), 2);
  const double c = std::cos(a), sn = std::sin(a);
  fe::PlanarNode p;
  p.x = P[0] + 0.2 * c;
  p.y = P[1] + 0.2 * sn;
  p.angle = 2.5;
  p.vx = -1.5 * c;
  p.vy = -1.5 * sn;
  p.angular_velocity = -7;
  beam.set_node_state(s, beam.nodes() - 1, p);
  CorotationalBeam::NodeState got = beam.node_state(s, beam.nodes() - 1);
  const double tol = 1e-15 * 8;  // a few roundings of unit-size numbers
  EXPECT_NEAR(got.position[0], p.x, tol);
  EXPECT_NEAR(got.position[1], p.y, tol);
  EXPECT_NEAR(std::remainder(got.angle - p.angle, 2 * M_PI), 0, tol);
  EXPECT_NEAR(got.velocity[0], p.vx, tol);
  EXPECT_NEAR(got.velocity[1], p.vy, tol);
  EXPECT_NEAR(got.angular_velocity, p.angular_velocity, tol);
  p.x -= 0.01 * sn;  // 0.01 off the line, moving off it at 0.5
  p.y += 0.01 * c;
  p.vx -= 0.5 * sn;
  p.vy += 0.5 * c;
  beam.set_node_state(s, beam.nodes() - 1, p);
  got = beam.node_state(s, beam.nodes() - 1);
  EXPECT_NEAR(got.position[0], P[0] + 0.2 * c, tol);
  EXPECT_NEAR(got.position[1], P[1] + 0.2 * sn, tol);
  EXPECT_NEAR(got.velocity[0], -1.5 * c, tol);
  EXPECT_NEAR(got.velocity[1], -1.5 * sn, tol);
}

}  // namespace
}  // namespace flexcrank::simbody
