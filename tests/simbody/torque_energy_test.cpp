// The Simbody slider-crank beyond the seed's model: slider mass and
// geometric stiffness against harmonic balance, the physical crank torque
// (against Simbody's power reports, between the representations, in the
// rigid limit, and in the energy balance), energy conservation without
// damping, steady state by shooting, and no allocation in the rod forces.
#include <atomic>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <new>

#include <gtest/gtest.h>

#include "flexcrank/hb/floquet.h"
#include "flexcrank/hb/harmonic_balance.h"
#include "flexcrank/hb/steady_state.h"
#include "flexcrank/simbody/consistent_slider_crank.h"
#include "flexcrank/simbody/node_body_slider_crank.h"
#include "flexcrank/simbody/time_domain.h"
#include "simbody/support.h"

// Counts every operator new of this test program (the allocation test).
// GCC sees through the replacement and misreads malloc/free as mismatched.
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"
namespace {
std::atomic<long> g_allocations{0};
}
void* operator new(std::size_t n) {
  ++g_allocations;
  if (void* p = std::malloc(n ? n : 1)) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t n) {
  return operator new(n);
}
void operator delete(void* p) noexcept {
  std::free(p);
}
void operator delete[](void* p) noexcept {
  std::free(p);
}
void operator delete(void* p, std::size_t) noexcept {
  std::free(p);
}
void operator delete[](void* p, std::size_t) noexcept {
  std::free(p);
}

namespace flexcrank::simbody {
namespace {

using fe::BoundaryCondition;
using fe::MassModel;
using testing::seed;
using testing::visit_samples;

struct Case {
  MassModel mass;
  BoundaryCondition bc;
};
std::string name(const ::testing::TestParamInfo<Case>& i) {
  return std::string(fe::to_string(i.param.mass)) + "_" + fe::to_string(i.param.bc);
}
class Representations : public ::testing::TestWithParam<Case> {};
INSTANTIATE_TEST_SUITE_P(All, Representations,
                         ::testing::Values(Case{MassModel::consistent, BoundaryCondition::slider},
                                           Case{MassModel::consistent, BoundaryCondition::pinned},
                                           Case{MassModel::lumped, BoundaryCondition::slider},
                                           Case{MassModel::lumped, BoundaryCondition::pinned}),
                         name);

// Max per-harmonic amplitude difference relative to the largest.
double harmonic_difference(const hb::PeriodicSolution& a, const hb::PeriodicSolution& b) {
  return hb::harmonic_error(a, b);
}

TimeDomainOptions accurate() {
  TimeDomainOptions o;
  o.max_cpu_s = 1e4;  // correctness, not speed: sanitizer builds run ~5x slower
  o.accuracy = 1e-10;
  o.tolerance = 1e-9;
  o.harmonics = 24;
  return o;
}

TEST_P(Representations, SliderMassAndGeometricStiffnessMatchHarmonicBalance) {
  // per-harmonic amplitudes within 1e-6 of the largest (integrator
  // accuracy 1e-10), now with a slider body (M4 = 1 kg, three times the
  // rod's mass) and with the geometric stiffness on (at 400 rad/s, where it
  // changes the answer by percent). Each variant must differ from the seed's
  // model by far more than the tolerance (10 times), or the check would not
  // see it; except that a slider mass cannot change the deformation of a rod
  // pinned at B (the model eliminates B's rows), which is checked instead.
  model::MechanismSpec s = seed(GetParam().mass, GetParam().bc, 0.2);
  const mechanism::PeriodicModel plain = model::make_periodic_model(s);
  for (int variant = 0; variant < 2; ++variant) {
    model::MechanismSpec v = s;
    v.slider_mass = 1.0;
    if (variant == 1) {
      v.geometric_stiffness = true;
      v.Omega = 400;
    }
    const mechanism::PeriodicModel m = model::make_periodic_model(v);
    const hb::HbResult ref = hb::HarmonicBalance(m, mechanism::Kinematics::exact, 24).solve(v.Omega);
    const hb::HbResult base = hb::HarmonicBalance(plain, mechanism::Kinematics::exact, 24).solve(v.Omega);
    ASSERT_EQ(ref.status, hb::HbStatus::ok);
    const TimeDomainResult r = time_domain_steady_state(m, v.Omega, accurate());
    ASSERT_EQ(r.status, TimeDomainResult::Status::ok) << r.message;
    const double err = harmonic_difference(r.steady, ref.solution);
    const double effect = harmonic_difference(base.solution, ref.solution);
    std::printf("%s, %s, %s: Simbody vs hb %.3g, effect of the variant %.3g\n", fe::to_string(GetParam().mass),
                fe::to_string(GetParam().bc), variant ? "M4 + geometric stiffness" : "M4", err, effect);
    EXPECT_LT(err, 1e-6);
    if (variant == 0 && GetParam().bc == BoundaryCondition::pinned) {
      EXPECT_LT(effect, 1e-12);
    } else {
      EXPECT_GT(effect, 1e-5);
    }
  }
}

TEST_P(Representations, SeedConclusionsHold) {
  // Fung & Chen: with the slider condition B moves along the axis (D_B
  // nonzero), pinned it does not; transverse amplitudes of the two
  // conditions are close, axial ones differ markedly (here: mid-node v
  // within 10%, mid-node u by more than a factor 2; measured 1.0000 and 3.0).
  // D_B is u_B / cos(phi): with the slider it is of the order of the axial
  // deformation (more than a tenth of the mid-node u), pinned it is zero by
  // construction (u_B = 0 is not a dof), so only the slider case is a check.
  const model::MechanismSpec sl = seed(GetParam().mass, BoundaryCondition::slider, 0.2);
  const model::MechanismSpec pi = seed(GetParam().mass, BoundaryCondition::pinned, 0.2);
  const mechanism::PeriodicModel ms = model::make_periodic_model(sl), mp = model::make_periodic_model(pi);
  const TimeDomainResult a = time_domain_steady_state(ms, 100, {}), b = time_domain_steady_state(mp, 100, {});
  ASSERT_EQ(a.status, TimeDomainResult::Status::ok);
  ASSERT_EQ(b.status, TimeDomainResult::Status::ok);
  const double DB = a.slider_displacement.cwiseAbs().maxCoeff(),
               DB_pinned = b.slider_displacement.cwiseAbs().maxCoeff();
  const std::string mid = std::to_string(ms.mid_node() + 1);
  const int us = ms.dofs().find("u_" + mid), vs = ms.dofs().find("v_" + mid);
  const int up = mp.dofs().find("u_" + mid), vp = mp.dofs().find("v_" + mid);
  const double v_ratio = a.steady.amplitude()(vs) / b.steady.amplitude()(vp);
  const double u_ratio = a.steady.amplitude()(us) / b.steady.amplitude()(up);
  std::printf("max |D_B| %.3g m (pinned %.3g); mid-node amplitude ratio slider/pinned: v %.4f, u %.4f\n", DB, DB_pinned,
              v_ratio, u_ratio);
  EXPECT_GT(DB, 0.1 * a.last_period.col(us).cwiseAbs().maxCoeff());
  EXPECT_EQ(DB_pinned, 0.0);
  EXPECT_NEAR(v_ratio, 1.0, 0.1);
  EXPECT_TRUE(u_ratio > 2 || u_ratio < 0.5) << u_ratio;
}

TEST(CrankTorque, NodeBodyTorqueTimesSpeedIsSimbodysInputPower) {
  // tau Omega = (power of the prescribed motions + power of the constraints)
  // as Simbody reports them, at every state: both are the rate of work done
  // on rod and slider (docs/model.md "Crank torque"); an algebraic identity
  // at each state, so to rounding (1e-9 of the largest power).
  for (BoundaryCondition bc : {BoundaryCondition::slider, BoundaryCondition::pinned}) {
    for (double M4 : {0.0, 0.1}) {
      model::MechanismSpec s = seed(MassModel::lumped, bc, 0.4);
      s.slider_mass = M4;
      const mechanism::PeriodicModel m = model::make_periodic_model(s);
      const NodeBodySliderCrank sys(m, s.Omega);
      double worst = 0, big = 0;
      visit_samples(sys, 1e-8, 0, sys.period(), 50, [&](const SimTK::State& st) {
        const double P = sys.matter().calcMotionPower(st) + sys.matter().calcConstraintPower(st);
        worst = std::max(worst, std::abs(sys.crank_torque(st) * s.Omega - P));
        big = std::max(big, std::abs(P));
      });
      std::printf("%s, M4 %.1f: |tau Omega - P| <= %.3g of max |P| = %.4g W\n", fe::to_string(bc), M4, worst / big,
                  big);
      EXPECT_LT(worst, 1e-9 * big);
    }
  }
}

TEST(CrankTorque, InYourOwnSystemWithGravityAndAPistonSpring) {
  // The node-body rod added to a caller's system that also has gravity (on
  // every node and the slider) and a spring from Ground to the slider (a
  // piston load): the torque formula subtracts the applied body forces, and
  // tau Omega is still what the prescribed motions and the constraints put
  // in (Simbody's reports), to rounding.
  model::MechanismSpec s = seed(MassModel::lumped, BoundaryCondition::slider, 0.3);
  s.slider_mass = 0.2;
  const mechanism::PeriodicModel m = model::make_periodic_model(s);
  SimTK::MultibodySystem system;
  SimTK::SimbodyMatterSubsystem matter(system);
  SimTK::GeneralForceSubsystem forces(system);
  const NodeBodySliderCrank rod(system, matter, forces, m, s.Omega);
  SimTK::Force::Gravity(forces, matter, -SimTK::YAxis, 9.81);
  SimTK::Force::TwoPointLinearSpring(forces, matter.Ground(), SimTK::Vec3(0), rod.slider_body(), SimTK::Vec3(0), 2e4,
                                     0.2);
  system.realizeTopology();
  EXPECT_THROW(rod.initial_state(), std::logic_error);
  double worst = 0, big = 0, torque_change = 0;
  const NodeBodySliderCrank alone(m, s.Omega);
  std::vector<double> plain;
  visit_samples(alone, 1e-8, 0, alone.period(), 30,
                [&](const SimTK::State& st) { plain.push_back(alone.crank_torque(st)); });
  size_t i = 0;
  visit_samples(rod, 1e-8, 0, rod.period(), 30, [&](const SimTK::State& st) {
    const double P = matter.calcMotionPower(st) + matter.calcConstraintPower(st);
    worst = std::max(worst, std::abs(rod.crank_torque(st) * s.Omega - P));
    big = std::max(big, std::abs(P));
    torque_change = std::max(torque_change, std::abs(rod.crank_torque(st) - plain[i++]));
  });
  std::printf("gravity + spring: |tau Omega - P| <= %.3g of max |P| = %.4g W; they change tau by up to %.3g N m\n",
              worst / big, big, torque_change);
  EXPECT_LT(worst, 1e-9 * big);
  EXPECT_GT(torque_change, 1.0);  // the loads matter, so the check sees them
}

TEST(CrankTorque, BothRepresentationsAgree) {
  // The carriers fed the lumped mass matrix against the node-body model:
  // torque from the rod's matrices against torque from Simbody's bodies,
  // over the second period (the start from rest rings the axial modes, whose
  // accelerations ~1e3 m/s^2 make the torque sensitive to their phase; with
  // the default damping they are gone after one period). Integrator
  // accuracy 1e-10 -> 1e-7 of the largest torque.
  for (BoundaryCondition bc : {BoundaryCondition::slider, BoundaryCondition::pinned}) {
    model::MechanismSpec s = seed(MassModel::lumped, bc, 0.4);
    s.slider_mass = 0.1;
    const mechanism::PeriodicModel m = model::make_periodic_model(s);
    const NodeBodySliderCrank nodes(m, s.Omega);
    const ConsistentSliderCrank carriers(m, s.Omega);
    std::vector<double> a, b;
    const double T = nodes.period();
    visit_samples(nodes, 1e-10, T, 2 * T, 40, [&](const SimTK::State& st) { a.push_back(nodes.crank_torque(st)); });
    visit_samples(carriers, 1e-10, T, 2 * T, 40,
                  [&](const SimTK::State& st) { b.push_back(carriers.crank_torque(st)); });
    double worst = 0, big = 0;
    for (size_t i = 0; i < a.size(); ++i) {
      worst = std::max(worst, std::abs(a[i] - b[i]));
      big = std::max(big, std::abs(a[i]));
    }
    std::printf("%s: node-body vs carriers torque %.3g of max |tau| = %.4g N m\n", fe::to_string(bc), worst / big, big);
    EXPECT_LT(worst, 1e-7 * big);
  }
}

TEST_P(Representations, RigidLimitTorqueIsTheRigidMechanismsInertiaTorque) {
  // As the rod stiffens the torque tends to Omega^2 dT1/dtheta, T1 the rigid
  // mechanism's kinetic energy at unit speed (closed form for the continuum
  // rod; the lumped rod's second moment is the trapezoid rule's, so that
  // case sums its node masses), and the difference is the deformation's
  // share, proportional to 1/E: ten times stiffer, ten times closer (within
  // 20%), and below 1e-4 of the largest torque at E = 1e14 Pa (500 times
  // steel). Central difference h = 1e-4: error ~1e-9, far below.
  model::MechanismSpec s = seed(GetParam().mass, GetParam().bc, 0.3);
  s.slider_mass = 0.1;
  const mechanism::SliderCrankKinematics k(s.r, s.L);
  const double rhoA = s.rho * s.A, rhoI = s.rho * s.I, L = s.L, r = s.r;
  const int n = s.elements;
  double second_moment = rhoA * L * L * L / 3;  // int rhoA s^2
  if (GetParam().mass == MassModel::lumped) {
    second_moment = 0;
    for (int i = 0; i <= n; ++i) {
      const double si = L * i / n;
      second_moment += (i == 0 || i == n ? 0.5 : 1.0) * rhoA * (L / n) * si * si;
    }
  }
  auto T1 = [&](double th) {
    const mechanism::RigidMotion mo = k.exact(th);
    const double w = -mo.phi1, Ax = -r * std::sin(th), Ay = r * std::cos(th);
    const double Aj = Ax * std::sin(mo.phi) + Ay * std::cos(mo.phi);  // A' . e_j
    const double h = 1e-6, xB1 = (k.exact(th + h).x_B - k.exact(th - h).x_B) / (2 * h);
    return 0.5 * (rhoA * L * (Ax * Ax + Ay * Ay) + w * rhoA * L * L * Aj + w * w * second_moment) +
           0.5 * rhoI * L * w * w + 0.5 * s.slider_mass * xB1 * xB1;
  };
  double deviation[2] = {0, 0}, big = 0;
  for (int stiff = 0; stiff < 2; ++stiff) {
    s.E = stiff ? 1e14 : 1e13;
    const mechanism::PeriodicModel m = model::make_periodic_model(s);
    const std::unique_ptr<SliderCrankSystem> sys = make_slider_crank_system(m, s.Omega);
    visit_samples(*sys, 1e-10, sys->period(), 2 * sys->period(), 24, [&](const SimTK::State& st) {
      const double th = s.Omega * st.getTime(), h = 1e-4;
      const double rigid = s.Omega * s.Omega * (T1(th + h) - T1(th - h)) / (2 * h);
      deviation[stiff] = std::max(deviation[stiff], std::abs(sys->crank_torque(st) - rigid));
      big = std::max(big, std::abs(rigid));
    });
  }
  std::printf("%s, %s: torque - rigid mechanism's: %.3g (E 1e13), %.3g (E 1e14) of max %.4g N m\n",
              fe::to_string(GetParam().mass), fe::to_string(GetParam().bc), deviation[0] / big, deviation[1] / big,
              big);
  EXPECT_NEAR(deviation[0] / deviation[1], 10, 2);
  EXPECT_LT(deviation[1], 1e-4 * big);
}

TEST_P(Representations, TorqueBalancesTheDissipationOverASteadyPeriod) {
  // In the steady state the motor's work per period is what damping
  // dissipates: int tau Omega dt = int q'^T Cd q' dt. Both integrands are
  // periodic and smooth, so the trapezoid rule on 256 samples is exact to
  // rounding; what is left is the integrator's error (accuracy 1e-11).
  const model::MechanismSpec s = seed(GetParam().mass, GetParam().bc, 0.3);
  const mechanism::PeriodicModel m = model::make_periodic_model(s);
  const std::unique_ptr<SliderCrankSystem> sys = make_slider_crank_system(m, s.Omega);
  const int S = 256;
  double work = 0, dissipated = 0, gross = 0;
  visit_samples(*sys, 1e-11, 2 * sys->period(), 3 * sys->period(), S, [&](const SimTK::State& st) {
    const double w = (st.getTime() > 2.5 * sys->period() && st.getTime() > 3 * sys->period() * (1 - 1e-12)) ? 0 : 1;
    const double P = sys->crank_torque(st) * s.Omega;
    work += w * P;
    gross += w * std::abs(P);
    dissipated += w * sys->dissipation_rate(st);
  });
  std::printf("%s, %s: work / dissipated - 1 = %.3g (gross / dissipated %.4g)\n", fe::to_string(GetParam().mass),
              fe::to_string(GetParam().bc), work / dissipated - 1, gross / dissipated);
  EXPECT_GT(dissipated, 0);
  EXPECT_NEAR(work, dissipated, 1e-5 * dissipated);  // measured 1e-10 .. 1e-7
}

TEST_P(Representations, WithoutDampingEnergyChangesByTheInputWork) {
  // alpha = beta = 0, two elements (highest mode ~1e5 rad/s): over a tenth
  // of a period from rest, kinetic + strain energy of rod and slider change
  // by the time integral of tau Omega (Simpson, 8000 intervals: ~100 per
  // cycle of the fastest mode, error ~1e-7), to integrator accuracy 1e-11.
  // The node-body model also against Simbody's own power reports and its
  // own kinetic energy.
  model::MechanismSpec s = seed(GetParam().mass, GetParam().bc, 0.3);
  s.rayleigh_alpha = s.rayleigh_beta = 0;
  s.elements = 2;
  s.slider_mass = 0.1;
  const mechanism::PeriodicModel m = model::make_periodic_model(s);
  const std::unique_ptr<SliderCrankSystem> sys = make_slider_crank_system(m, s.Omega);
  const int S = 8000;
  const bool node_body = GetParam().mass == MassModel::lumped;
  double E0 = 0, E1 = 0, work = 0, gross = 0, simbody_work = 0;
  int i = 0;
  visit_samples(*sys, 1e-11, 0, sys->period() / 10, S, [&](const SimTK::State& st) {
    const double E = sys->kinetic_energy(st) + sys->strain_energy(st);
    if (i == 0) E0 = E;
    E1 = E;
    const double wgt = (i == 0 || i == S) ? 1 : (i % 2 ? 4 : 2);
    const double P = sys->crank_torque(st) * s.Omega;
    work += wgt * P;
    gross += wgt * std::abs(P);
    if (node_body) simbody_work += wgt * (sys->matter().calcMotionPower(st) + sys->matter().calcConstraintPower(st));
    ++i;
  });
  const double h = sys->period() / 10 / S;
  work *= h / 3;
  gross *= h / 3;
  simbody_work *= h / 3;
  if (node_body) {
    // The crank torque checked in Simbody's own terms: the powers of the prescribed
    // motions and of the time-dependent constraint, as Simbody reports them.
    std::printf("  node-body: Simbody's motion + constraint work %.8g J\n", simbody_work);
    EXPECT_NEAR(E1 - E0, simbody_work, 1e-6 * gross);
  }
  std::printf("%s, %s: energy change %.8g J, input work %.8g J, difference %.3g of the gross %.4g J\n",
              fe::to_string(GetParam().mass), fe::to_string(GetParam().bc), E1 - E0, work,
              std::abs(E1 - E0 - work) / gross, gross);
  EXPECT_NEAR(E1 - E0, work, 1e-6 * gross);
}

void shooting_reaches_the_steady_state_of_a_lightly_damped_rod(Case c) {
  // alpha = 0, beta = 1e-5 s: the first bending mode decays by only ~15% per
  // period (largest Floquet multiplier ~0.85: ~110 periods to 1e-8 period
  // after period) while the stiff axial modes stay heavily damped. Shooting
  // with Simbody's monodromy: the harmonic-balance answer to 1e-6,
  // in 2 N + 3 periods at most, with Simbody's multiplier = hb's Floquet
  // one to 1e-4 (its difference quotients carry the integrator's error).
  // (The shipped light model, beta = 1e-7, leaves the axial modes ringing:
  // ~1e5 CPodes steps per period, so shooting costs ~1 min there; the CLI
  // offers it, the test does not wait for it.)
  model::MechanismSpec s = seed(c.mass, c.bc, 0.2);
  s.rayleigh_alpha = 0;
  s.rayleigh_beta = 1e-5;
  const mechanism::PeriodicModel m = model::make_periodic_model(s);
  const hb::HbResult ref = hb::HarmonicBalance(m, mechanism::Kinematics::exact, 24).solve(s.Omega);
  ASSERT_EQ(ref.status, hb::HbStatus::ok);
  const mechanism::PeriodicModelAtSpeed at(m, s.Omega, mechanism::Kinematics::exact);
  const double mu = hb::floquet(at.homogeneous(), hb::default_floquet_steps(m, s.Omega)).max_multiplier;
  TimeDomainOptions o = accurate();
  o.steady = SteadyMethod::shooting;
  o.tolerance = 1e-7;  // as the CLI default: the estimate carries the integrator error, ~1e-8 here
  const TimeDomainResult r = time_domain_steady_state(m, s.Omega, o);
  ASSERT_EQ(r.status, TimeDomainResult::Status::ok) << r.message;
  const double err = harmonic_difference(r.steady, ref.solution);
  std::printf("%s, %s: shooting vs hb %.3g in %d periods (%d Newton), mu %.8f (hb %.8f), %.3g s CPU\n",
              fe::to_string(c.mass), fe::to_string(c.bc), err, r.periods, r.newton_iterations, r.floquet_multiplier, mu,
              r.cpu_s);
  EXPECT_LT(err, 1e-6);
  EXPECT_LE(r.periods, 2 * m.size() + 3);
  EXPECT_NEAR(r.floquet_multiplier, mu, 1e-4);
  EXPECT_GT(mu, 0.8);  // light damping indeed
}

TEST(Shooting, ReachesTheSteadyStateOfALightlyDampedRod) {
  // 7-13 s CPU per case: two cases cover both representations and both ends.
  shooting_reaches_the_steady_state_of_a_lightly_damped_rod({MassModel::consistent, BoundaryCondition::slider});
  shooting_reaches_the_steady_state_of_a_lightly_damped_rod({MassModel::lumped, BoundaryCondition::pinned});
}

TEST_P(Representations, RodForceDoesNotAllocate) {
  // calcForce works in preallocated space (a Simbody cache entry): not one
  // operator new while the force element runs, geometric stiffness on.
  model::MechanismSpec s = seed(GetParam().mass, GetParam().bc, 0.2);
  s.geometric_stiffness = true;
  const mechanism::PeriodicModel m = model::make_periodic_model(s);
  const std::unique_ptr<SliderCrankSystem> sys = make_slider_crank_system(m, s.Omega);
  SimTK::State st = sys->initial_state();
  sys->set_state(st, 0.01, Eigen::VectorXd::Constant(m.size(), 1e-6), Eigen::VectorXd::Constant(m.size(), 1e-4));
  const SimTK::Force& rod = sys->rod_force();
  SimTK::Vector_<SimTK::SpatialVec> bodies(sys->matter().getNumBodies(),
                                           SimTK::SpatialVec(SimTK::Vec3(0), SimTK::Vec3(0)));
  SimTK::Vector_<SimTK::Vec3> particles(0);
  SimTK::Vector mobility(st.getNU(), 0.0);
  rod.calcForceContribution(st, bodies, particles, mobility);  // first call may set up
  const long before = g_allocations.load();
  for (int i = 0; i < 10; ++i) rod.calcForceContribution(st, bodies, particles, mobility);
  EXPECT_EQ(g_allocations.load() - before, 0);
  EXPECT_GT(mobility.normRMS(), 0.0);
}

}  // namespace
}  // namespace flexcrank::simbody
