// The slider-crank rebuilt on the corotational beam: against the
// prescribed-frame node-body model with geometric stiffness, the energy
// balance of the torque-driven crank with a piston load, and the flywheel's
// speed fluctuation against the rigid mechanism's.
#include <array>
#include <cmath>
#include <cstdio>
#include <functional>
#include <memory>

#include <gtest/gtest.h>

#include "flexcrank/model/model_loader.h"
#include "flexcrank/simbody/integrators.h"
#include "flexcrank/simbody/node_body_slider_crank.h"
#include "support/bundled_models.h"
#include "support/corotational_slider_crank.h"

namespace flexcrank::simbody {
namespace {

using namespace SimTK;

model::MechanismSpec seed() {
  return flexcrank::testing::bundled();
}

// CPodes from the system's initial state, calling visit at t_i = t0 + i dt.
void integrate(const MultibodySystem& sys, const State& s0, double accuracy, double t0, double dt, int samples,
               const std::function<void(const State&)>& visit) {
  std::vector<double> times;
  for (int i = 0; i < samples; ++i) times.push_back(t0 + i * dt);
  visit_times(sys, s0, times, accuracy, visit);
}

// The corotational rod's nodal deformation in the rigid rod frame (origin
// A, e_i along the rigid AB): u_i, v_i, psi_i per node, as the
// prescribed-frame model's nodal vector.
::Eigen::VectorXd rigid_frame_dofs(const CorotationalSliderCrank& m, const State& s) {
  const double r = m.options().r, L = m.options().L, th = m.crank().getOneQ(s, 0);
  const double phi = std::asin(r / L * std::sin(th)), a = -phi;
  const Vec3 A(r * std::cos(th), r * std::sin(th), 0), ei(std::cos(a), std::sin(a), 0),
      ej(-std::sin(a), std::cos(a), 0);
  const int n = m.rod().nodes();
  ::Eigen::VectorXd q(3 * n);
  for (int i = 0; i < n; ++i) {
    const MobilizedBody& b = m.rod().node(i);
    const Vec3 d = b.getBodyOriginLocation(s) - A;
    const UnitVec3 x = b.getBodyRotation(s).x();
    double psi = std::atan2(x[1], x[0]) - a;
    psi -= 2 * Pi * std::round(psi / (2 * Pi));
    q(3 * i) = dot(d, ei) - i * L / (n - 1);
    q(3 * i + 1) = dot(d, ej);
    q(3 * i + 2) = psi;
  }
  return q;
}

struct Comparison {
  double v, psi, u;        // max difference / max of the prescribed-frame model, per kind
  double u_vs_shortening;  // max |du - (-sum (dv)^2 / 2l)| / max |du|
  double v_over_L;         // max |v| / L
  double torque;           // crank torque difference / largest
  double D_B_total;        // max |D_B_total (prescribed frame) - D_B (corotational)| / max |D_B (corotational)|
  double D_B_linear;       // the same for the linear part D_B = u_B / cos(phi)
};

// Rayleigh alpha [1/s]: the corotational beam's (on the node velocities
// relative to the chord AB) and the prescribed-frame model's (alpha M on
// the elastic coordinates in the rigid frame).
Comparison compare_with_prescribed_frame(int n, double E_factor, double alpha_corotational = 0,
                                         double alpha_prescribed = 0) {
  model::MechanismSpec s = seed();
  s.elements = n;
  s.E *= E_factor;
  s.mass = fe::MassModel::lumped;
  s.rayleigh_alpha = alpha_corotational;
  s.geometric_stiffness = true;
  CorotationalSliderCrankOptions o = corotational_options(s);
  o.element = fe::CorotationalElementKind::two_node_lumped;  // the node-body model's lumped masses
  const CorotationalSliderCrank corot(model::make_section(s), o);
  s.rayleigh_alpha = alpha_prescribed;
  const mechanism::PeriodicModel pm = model::make_periodic_model(s);
  const NodeBodySliderCrank prescribed(pm, s.Omega);
  const double T = 2 * Pi / s.Omega, l = s.L / n;
  const int samples = 32;
  std::vector<::Eigen::VectorXd> qc, qp;
  std::vector<double> tc, tp, dc, dp, dl;  // torques; D_B corotational, D_B_total and D_B prescribed frame
  integrate(corot.system(), corot.initial_state(), 1e-10, 2 * T, T / samples, samples, [&](const State& st) {
    qc.push_back(rigid_frame_dofs(corot, st));
    const CorotationalSliderCrank::Sample x = corot.sample(st);
    tc.push_back(x.crank_torque);
    dc.push_back(x.D_B);
  });
  integrate(prescribed.system(), prescribed.initial_state(), 1e-10, 2 * T, T / samples, samples, [&](const State& st) {
    ::Eigen::VectorXd q, qd;
    prescribed.nodal_state(st, q, qd);
    qp.push_back(q);
    tp.push_back(prescribed.crank_torque(st));
    const double cos_phi = std::cos(pm.kinematics().exact(s.Omega * st.getTime()).phi), u_B = q(3 * n);
    dp.push_back((u_B - pm.mesh().foreshortening(q).f) / cos_phi);
    dl.push_back(u_B / cos_phi);
  });
  double dt = 0, ts = 0, dd = 0, ddl = 0, ds = 0;
  for (size_t i = 0; i < tc.size(); ++i) {
    dt = std::max(dt, std::abs(tc[i] - tp[i]));
    ts = std::max(ts, std::abs(tp[i]));
    dd = std::max(dd, std::abs(dp[i] - dc[i]));
    ddl = std::max(ddl, std::abs(dl[i] - dc[i]));
    ds = std::max(ds, std::abs(dc[i]));
  }
  double diff[3] = {0, 0, 0}, scale[3] = {0, 0, 0}, u_residual = 0;
  for (size_t i = 0; i < qp.size(); ++i) {
    double shortening = 0;  // the chords' foreshortening up to node j
    for (int j = 0; j <= n; ++j) {
      if (j > 0) shortening += std::pow(qp[i](3 * j + 1) - qp[i](3 * j - 2), 2) / (2 * l);
      for (int k = 0; k < 3; ++k) {
        diff[k] = std::max(diff[k], std::abs(qc[i](3 * j + k) - qp[i](3 * j + k)));
        scale[k] = std::max(scale[k], std::abs(qp[i](3 * j + k)));
      }
      u_residual = std::max(u_residual, std::abs(qc[i](3 * j) - qp[i](3 * j) + shortening));
    }
  }
  const Comparison c{diff[1] / scale[1],
                     diff[2] / scale[2],
                     diff[0] / scale[0],
                     u_residual / diff[0],
                     scale[1] / s.L,
                     dt / ts,
                     dd / ds,
                     ddl / ds};
  std::printf(
      "n = %d, E x %g: |v| / L = %.3g; corotational - prescribed frame: v %.3g, psi %.3g, u %.3g (of their "
      "largest); u minus the chords' foreshortening: %.3g of the u difference; crank torque %.3g of %.4g N m; "
      "slider displacement %.3g (second order), %.3g (linear part) of %.3g m\n",
      n, E_factor, c.v_over_L, c.v, c.psi, c.u, c.u_vs_shortening, c.torque, ts, c.D_B_total, c.D_B_linear, ds);
  return c;
}

TEST(CorotationalSliderCrank, AgreesWithThePrescribedFrameModelWithGeometricStiffness) {
  // Small deformations: the corotational beam against the node-body
  // prescribed-frame model (same lumped masses, beta damping only,
  // geometric stiffness on) over the third period, nodal dofs in the rigid
  // frame. The prescribed-frame model is linear in the deformation (its
  // axial force is the rigid rod's); the corotational one is geometrically
  // exact for rigid motions. So:
  // - v and psi differ at the order of the deformation itself, O(|v| / L)
  //   relative (measured 0.4-0.5 |v| / L), and the difference falls with it
  //   (E x 10: deformation / 10, quasi-static at 100 rad/s);
  // - u differs by the chords' foreshortening sum (dv)^2 / 2l, which the
  //   linear model has not: second order, but larger than the axial
  //   stretch itself here; the rest of the u difference is a small part.
  // - the physical crank torques (the generalized force of theta,
  //   and the prescribed motion's torque here) agree to 2.5e-4 of the
  //   largest, 3e-6 with E x 10.
  // The element count does not change this (not a discretisation effect).
  // - The slider's displacement: the linear part u_B / cos(phi) misses the
  //   end shortening f = int v'^2 / 2 (off by more than the whole
  //   displacement: measured 1.05 of it), the second-order D_B_total =
  //   (u_B - f) / cos(phi) agrees to the element's error, which falls like
  //   1 / n^2: the 2-node corotational element's chords shorten by
  //   sum (dv)^2 / 2l and miss the bending inside each element that the
  //   Timoshenko interpolation's f carries (measured 5.4e-2 at n = 4, 1.4e-2
  //   at n = 8, ratio 3.9).
  Comparison a{}, a8{};
  for (int n : {4, 8}) {
    const Comparison c = compare_with_prescribed_frame(n, 1);
    EXPECT_LT(c.v, 1.0 * c.v_over_L) << n;
    EXPECT_LT(c.psi, 1.0 * c.v_over_L) << n;
    EXPECT_GT(c.u, 1.0) << n;  // the foreshortening dominates the axial difference
    EXPECT_LT(c.u_vs_shortening, 0.1) << n;
    EXPECT_LT(c.torque, 1.0 * c.v_over_L) << n;  // the physical crank torque of both
    EXPECT_GT(c.D_B_linear, 0.9) << n;
    EXPECT_LT(c.D_B_total, 2.0 / (n * n)) << n;  // about 2.3x the measured element error
    (n == 4 ? a : a8) = c;
  }
  EXPECT_GT(a.D_B_total / a8.D_B_total, 3.0);  // second order in the element length
  const Comparison b = compare_with_prescribed_frame(4, 10);
  EXPECT_NEAR(a.v_over_L / b.v_over_L, 10, 0.5);  // quasi-static: deformation ~ 1 / E
  EXPECT_GT(a.v / b.v, 5);                        // the relative difference falls with the deformation
  EXPECT_GT(a.psi / b.psi, 5);
}

// The corotational beam's mass-proportional damping (relative to the chord
// AB) is the prescribed-frame model's alpha M (relative to the rigid rod
// frame) in the small-deformation limit: with alpha = 100 1/s on both
// (zeta = 0.07 in the first bending mode, ~724 rad/s), which damps the
// start's transient over the three periods compared, they differ by as
// little as without it (O(|v| / L), the frames' difference), while the
// corotational beam with alpha against the prescribed frame without it
// differs by many times more (measured v 1.09e-3 of the largest with alpha
// on both, 1.10e-3 without, 2.6e-2 with alpha on the corotational beam
// only).
TEST(CorotationalSliderCrank, MassDampingIsThePrescribedFramesAlpha) {
  const Comparison none = compare_with_prescribed_frame(4, 1);
  const Comparison both = compare_with_prescribed_frame(4, 1, 100, 100);
  const Comparison one = compare_with_prescribed_frame(4, 1, 100, 0);
  EXPECT_LT(both.v, 1.0 * both.v_over_L);
  EXPECT_LT(both.psi, 1.0 * both.v_over_L);
  EXPECT_LT(both.torque, 1.0 * both.v_over_L);
  EXPECT_LT(both.v, 2 * none.v);
  EXPECT_GT(one.v, 10 * both.v);
}

// A torque-driven crank with a flywheel, a slider mass, a gas force table,
// Coulomb friction and gravity.
CorotationalSliderCrankOptions loaded(const model::MechanismSpec& s) {
  CorotationalSliderCrankOptions o = corotational_options(s);
  o.torque_driven = true;
  o.flywheel_inertia = 0.05;  // kg m^2: ~250 J at 100 rad/s against the rod's ~4 J
  o.stall_torque = 20;
  o.free_speed = 200;  // T(100 rad/s) = 10 N m
  o.slider_mass = 0.2;
  o.gas_theta = {0, Pi / 6, Pi / 2, Pi, 3 * Pi / 2, 11 * Pi / 6};
  o.gas_force = {500, 300, 100, 0, 0, 100};  // N, towards the crank
  o.friction = 0.1;
  o.friction_speed = 0.01;
  o.gravity = true;
  return o;
}

TEST(CorotationalSliderCrank, PrescribedCrankEnergyBalance) {
  // The prescribed motion's torque (from Simbody's motion multipliers):
  // its work, with the gas force, friction and gravity, balances the energy
  // change and the dissipation, and over a steady period its mean is the
  // dissipated power / Omega (the seed's load-free model: ~3e-3 N m).
  const model::MechanismSpec s = seed();
  CorotationalSliderCrankOptions o = loaded(s);
  o.torque_driven = false;
  const CorotationalSliderCrank m(model::make_section(s), o);
  const State s0 = m.initial_state();
  const double E0 = m.mechanical_energy(s0), T = 2 * Pi / s.Omega;
  double worst = 0, gross = 0;
  integrate(m.system(), s0, 1e-9, 0, T / 50, 101, [&](const State& st) {
    const CorotationalSliderCrank::Work w = m.work(st);
    gross = std::max(gross, std::abs(w.drive) + std::abs(w.gas) + std::abs(w.friction) + w.dissipation);
    worst = std::max(worst, std::abs(m.mechanical_energy(st) - E0 - (w.drive + w.gas + w.friction - w.dissipation)));
  });
  std::printf("prescribed crank: energy balance over 2 periods %.3g J of %.3g J gross\n", worst, gross);
  EXPECT_GT(gross, 10.0);
  EXPECT_LT(worst, 1e-6 * gross);
}

TEST(CorotationalSliderCrank, TorqueDrivenEnergyBalance) {
  // Motor work + gas work + friction work - beam dissipation = change of
  // kinetic + strain + gravity energy, over two periods (the works are z
  // states integrated with the motion; CPodes at 1e-9). Need 1e-6 of the
  // gross work: the integrator's relative accuracy with margin.
  const model::MechanismSpec s = seed();
  const CorotationalSliderCrank m(model::make_section(s), loaded(s));
  const State s0 = m.initial_state();
  const double E0 = m.mechanical_energy(s0), T = 2 * Pi / s.Omega;
  double worst = 0, gross = 0;
  double w_min = INFINITY, w_max = 0;
  integrate(m.system(), s0, 1e-9, 0, T / 50, 101, [&](const State& st) {
    const CorotationalSliderCrank::Work w = m.work(st);
    gross = std::max(gross, std::abs(w.drive) + std::abs(w.gas) + std::abs(w.friction) + w.dissipation);
    worst = std::max(worst, std::abs(m.mechanical_energy(st) - E0 - (w.drive + w.gas + w.friction - w.dissipation)));
    w_min = std::min(w_min, m.crank().getOneU(st, 0));
    w_max = std::max(w_max, m.crank().getOneU(st, 0));
  });
  const CorotationalSliderCrank::Work w = m.work(m.initial_state());
  EXPECT_EQ(w.drive, 0.0);
  std::printf("energy balance over 2 periods: %.3g J of %.3g J gross; crank speed %.6g .. %.6g rad/s\n", worst, gross,
              w_min, w_max);
  EXPECT_GT(gross, 10.0);
  EXPECT_LT(worst, 1e-6 * gross);
  EXPECT_LT(w_min, w_max - 0.01);  // the speed fluctuates
}

// The rigid slider-crank with the same lumped masses (nodes m_i, J_i at
// s_i = i L / n), slider mass, flywheel, motor, gas force and gravity:
// I(theta) w' + I'(theta) w^2 / 2 = T(w) - F(theta) x_B'(theta) - g sum m y'(theta),
// integrated with RK4 (sub steps per sample). Returns w at t = k dt, k = 0..samples-1.
std::vector<double> rigid_speed(const CorotationalSliderCrankOptions& o, const CorotationalSliderCrank& m, double dt,
                                int samples, int sub = 400) {
  const fe::CorotationalLayout& rod = m.rod().layout();  // node masses and stations
  const size_t n = static_cast<size_t>(rod.nodes());
  const double r = o.r, L = o.L, lambda = r / L;
  // Generalized inertia and the potential/gas generalized force at theta.
  auto inertia = [&](double th) {
    const double phi = std::asin(lambda * std::sin(th)), a1 = -lambda * std::cos(th) / std::cos(phi);  // alpha'
    double I = o.flywheel_inertia;
    for (size_t i = 0; i < n; ++i) {
      const double si = rod.station[i], a = -phi;
      const double dx = -r * std::sin(th) - si * std::sin(a) * a1, dy = r * std::cos(th) + si * std::cos(a) * a1;
      I += rod.mass[i] * (dx * dx + dy * dy) + rod.rotary_inertia[i] * a1 * a1;
    }
    const double xB1 = -r * std::sin(th) - L * std::sin(phi) * lambda * std::cos(th) / std::cos(phi);
    return I + o.slider_mass * xB1 * xB1;
  };
  auto load = [&](double th) {  // -F x_B' - g sum m y'
    const double phi = std::asin(lambda * std::sin(th)), a1 = -lambda * std::cos(th) / std::cos(phi);
    const double xB1 = -r * std::sin(th) - L * std::sin(phi) * lambda * std::cos(th) / std::cos(phi);
    double Q = -m.gas_force(th) * xB1;
    if (o.gravity) {
      for (size_t i = 0; i < n; ++i) {
        Q -= o.g * rod.mass[i] * (r * std::cos(th) + rod.station[i] * std::cos(-phi) * a1);
      }
    }
    return Q;
  };
  auto rhs = [&](double th, double w, double& dth, double& dw) {
    const double h = 1e-6, I = inertia(th), I1 = (inertia(th + h) - inertia(th - h)) / (2 * h);
    dth = w;
    dw = (m.motor_torque(w) + load(th) - 0.5 * I1 * w * w) / I;
  };
  std::vector<double> out;
  double th = 0, w = o.Omega;
  const double h = dt / sub;  // RK4 steps per sample: sub
  for (int k = 0; k < samples; ++k) {
    out.push_back(w);
    for (int j = 0; j < sub; ++j) {
      double k1t, k1w, k2t, k2w, k3t, k3w, k4t, k4w;
      rhs(th, w, k1t, k1w);
      rhs(th + h / 2 * k1t, w + h / 2 * k1w, k2t, k2w);
      rhs(th + h / 2 * k2t, w + h / 2 * k2w, k3t, k3w);
      rhs(th + h * k3t, w + h * k3w, k4t, k4w);
      th += h / 6 * (k1t + 2 * k2t + 2 * k3t + k4t);
      w += h / 6 * (k1w + 2 * k2w + 2 * k3w + k4w);
    }
  }
  return out;
}

TEST(CorotationalSliderCrank, CrankSpeedWithAFlywheelApproachesTheRigidMechanism) {
  // The crank speed with a flywheel over two periods from the rigid start
  // (motor, gas force, gravity, slider mass; no friction: the rigid model
  // would need the guide force): it rises from 100 to 126 rad/s with a
  // fluctuation from the gas force and the rod's inertia. Against the rigid
  // mechanism with the same masses: in the stiff limit the difference,
  // relative to the rigid speed's range, falls like the deformation, 1 / E
  // (measured 1e-3, 9e-5, 9e-6 for E x 1, 10, 100).
  model::MechanismSpec s = seed();
  CorotationalSliderCrankOptions o = loaded(s);
  o.friction = 0;
  const double T = 2 * Pi / s.Omega, dt = T / 50;
  const int samples = 101;
  double previous = INFINITY;
  for (double factor : {1.0, 10.0, 100.0}) {
    model::MechanismSpec sk = s;
    sk.E *= factor;
    const fe::BeamSection section = model::make_section(sk);
    const CorotationalSliderCrank m(section, o);
    const std::vector<double> rigid = rigid_speed(o, m, dt, samples);
    std::vector<double> flexible;
    integrate(m.system(), m.initial_state(), 1e-10, 0, dt, samples,
              [&](const State& st) { flexible.push_back(m.crank().getOneU(st, 0)); });
    double diff = 0, lo = INFINITY, hi = -INFINITY;
    for (int k = 0; k < samples; ++k) {
      diff = std::max(diff, std::abs(flexible[static_cast<size_t>(k)] - rigid[static_cast<size_t>(k)]));
      lo = std::min(lo, rigid[static_cast<size_t>(k)]);
      hi = std::max(hi, rigid[static_cast<size_t>(k)]);
    }
    std::printf("E x %g: crank speed, flexible - rigid: %.3g rad/s of the rigid range %.4g .. %.4g (%.3g)\n", factor,
                diff, lo, hi, diff / (hi - lo));
    if (factor > 1) {
      EXPECT_LT(diff / (hi - lo), previous / 5) << factor;
    }
    previous = diff / (hi - lo);
  }
  EXPECT_LT(previous, 1e-3);
}

TEST(CorotationalSliderCrank, SteadySpeedFluctuationApproachesTheRigidMechanism) {
  // The compressor's settled state (models/fung_chen_1997_compressor.urdf
  // without friction: the rigid model would need the guide force): after 30
  // nominal periods (the flywheel's time constant J w_free / T_stall is 1.7
  // of them) the crank speed's mean and its fluctuation range over the last
  // two nominal periods (more than a revolution) against the rigid
  // mechanism's. Stiff limit: both differences fall like 1 / E (measured
  // mean 1.8e-4 -> 1.6e-5, fluctuation range 6.4 rad/s to 6.7e-4 -> 7.4e-5
  // for E x 1 -> 10; E x 100 gives 1.6e-6 and 1.4e-5, the range then near
  // the integrators' floor, and is not run: 17 s more).
  model::MechanismSpec s = model::load_model(std::string(FLEXCRANK_MODELS_DIR) + "/fung_chen_1997_compressor.urdf");
  CorotationalSliderCrankOptions o = corotational_options(s);
  o.friction = 0;
  const double T = 2 * Pi / s.Omega, dt = T / 100;
  const int window = 200, start = 2800;  // samples: the last two of 30 nominal periods
  auto stats = [&](const std::vector<double>& w) {
    double lo = INFINITY, hi = -INFINITY, mean = 0;
    for (size_t k = start; k < w.size(); ++k) {
      lo = std::min(lo, w[k]);
      hi = std::max(hi, w[k]);
      mean += w[k] / window;
    }
    return std::array<double, 3>{mean, hi - lo, lo};
  };
  double previous_mean = INFINITY, previous_range = INFINITY;
  for (double factor : {1.0, 10.0}) {
    model::MechanismSpec sk = s;
    sk.E *= factor;
    const fe::BeamSection section = model::make_section(sk);
    const CorotationalSliderCrank m(section, o);
    // RK4 at h = T / 4000: (Omega h)^4 ~ 1e-11.
    const std::array<double, 3> rigid = stats(rigid_speed(o, m, dt, start + window, 40));
    std::vector<double> w;
    integrate(m.system(), m.initial_state(), 1e-9, 0, dt, start + window,
              [&](const State& st) { w.push_back(m.crank().getOneU(st, 0)); });
    const std::array<double, 3> flex = stats(w);
    const double dmean = std::abs(flex[0] - rigid[0]) / rigid[0], drange = std::abs(flex[1] - rigid[1]) / rigid[1];
    std::printf("E x %g: settled speed %.6g (rigid %.6g), fluctuation %.5g (rigid %.5g) rad/s: %.3g, %.3g\n", factor,
                flex[0], rigid[0], flex[1], rigid[1], dmean, drange);
    if (factor > 1) {
      EXPECT_LT(dmean, previous_mean / 5) << factor;
      EXPECT_LT(drange, previous_range / 5) << factor;
    }
    previous_mean = dmean;
    previous_range = drange;
  }
  EXPECT_LT(previous_mean, 3e-5);
  EXPECT_LT(previous_range, 1.5e-4);
}

TEST(CorotationalSliderCrank, ReactionsAndAxialForceAreConsistent) {
  // Prescribed crank, seed model: (1) the reactions at A and B, from Newton
  // on the end nodes, balance the whole rod: R_A + R_B + gravity = sum m a
  // (the beam's forces are internal); (2) the axial force of each element
  // against the rigid rod's N(s) at its middle (PeriodicModel::axial_force,
  // the polynomial of the geometric stiffness): the lumped chain's N is the
  // continuous one at element midpoints up to O(l^2), the rod's own axial
  // dynamics and the deformation: within 1% (measured 3e-3 and 5e-3).
  for (int n : {4, 8}) {
    model::MechanismSpec s = seed();
    s.elements = n;
    s.mass = fe::MassModel::lumped;
    CorotationalSliderCrankOptions o = corotational_options(s);
    o.gravity = true;
    o.element = fe::CorotationalElementKind::two_node_lumped;  // the lumped chain, one element per sub-element
    const CorotationalSliderCrank m(model::make_section(s), o);
    const mechanism::PeriodicModel pm = model::make_periodic_model(s);
    const double T = 2 * Pi / s.Omega;
    double balance = 0, force_scale = 0, dN = 0, N_scale = 0, peak = 0;
    integrate(m.system(), m.initial_state(), 1e-10, 2 * T, T / 16, 16, [&](const State& st) {
      const CorotationalSliderCrank::Sample x = m.sample(st);
      Vec3 sum_ma(0);
      double mass = 0;
      for (int i = 0; i < m.rod().nodes(); ++i) {
        const MobilizedBody& b = m.rod().node(i);
        sum_ma += b.getBodyMass(st) * b.getBodyOriginAcceleration(st);
        mass += b.getBodyMass(st);
      }
      const Vec2 R = x.reaction_A + x.reaction_B + Vec2(0, -mass * o.g);
      balance = std::max(balance, std::max(std::abs(R[0] - sum_ma[0]), std::abs(R[1] - sum_ma[1])));
      force_scale = std::max(force_scale, std::max(x.reaction_A.norm(), x.reaction_B.norm()));
      const std::array<double, 3> N = pm.axial_force(st.getTime(), s.Omega, mechanism::Kinematics::exact);
      for (int e = 0; e < n; ++e) {
        const double sm = (e + 0.5) * s.L / n, Nr = N[0] + N[1] * sm + N[2] * sm * sm;
        dN = std::max(dN, std::abs(x.resultants[static_cast<size_t>(e)].N - Nr));
        N_scale = std::max(N_scale, std::abs(Nr));
      }
      peak = std::max(peak, x.peak_stress);
    });
    std::printf(
        "n = %d: reaction balance %.3g N of %.3g N; axial force vs rigid N(s_mid) %.3g of %.3g N; peak "
        "stress %.4g MPa\n",
        n, balance, force_scale, dN, N_scale, peak / 1e6);
    EXPECT_LT(balance, 1e-9 * force_scale);
    EXPECT_LT(dN, 0.01 * N_scale);
    EXPECT_GT(peak, 0);
  }
}

}  // namespace
}  // namespace flexcrank::simbody

namespace flexcrank::simbody {
namespace {

TEST(CorotationalSliderCrank, RestStateIsTheRigidMechanismOnItsConstraints) {
  // At any time: the rigid mechanism, exactly on the constraints (B on the
  // X axis, the slider at B's x) in position and velocity, undeformed;
  // rest_state(0) is initial_state().
  model::MechanismSpec s = seed();
  s.slider_mass = 0.05;
  const CorotationalSliderCrank m(model::make_section(s), corotational_options(s));
  const double t = 1.1 / s.Omega;  // theta = 1.1 rad
  const State st = m.rest_state(t);
  EXPECT_LT(st.getQErr().normInf(), 1e-15);
  EXPECT_LT(st.getUErr().normInf(), 1e-13);
  EXPECT_LT(m.rod().strain_energy(st), 1e-20);
  const fe::PlanarNode B = m.rod().planar_nodes(st).back();
  const double phi = std::asin(s.lambda() * std::sin(1.1));
  EXPECT_NEAR(B.x, s.r * std::cos(1.1) + s.L * std::cos(phi), 1e-15);
  EXPECT_NEAR(B.angle, -phi, 1e-15);
  EXPECT_NEAR(m.slider_body().getOneQ(st, 0), B.x, 1e-15);
  EXPECT_NEAR(m.slider_body().getOneU(st, 0), B.vx, 1e-13);
  const State a = m.rest_state(0), b = m.initial_state();
  EXPECT_EQ((a.getQ() - b.getQ()).normInf(), 0.0);
  const CorotationalSliderCrank bare(model::make_section(seed()), corotational_options(seed()));
  EXPECT_THROW(bare.slider_body(), std::logic_error);
}

TEST(CorotationalBeam, SetNodeStateRoundTrips) {
  // A node state set in Ground reads back the same, node 0 (its angle on
  // the crank's pin) and an interior node (Planar).
  const model::MechanismSpec s = seed();
  const CorotationalSliderCrank m(model::make_section(s), corotational_options(s));
  State st = m.rest_state(0.3 / s.Omega);
  for (int i : {0, 3}) {
    fe::PlanarNode p = m.rod().planar_nodes(st)[static_cast<size_t>(i)];
    p.angle += 1e-3;
    p.angular_velocity -= 2.0;
    if (i > 0) {
      p.x += 1e-5;
      p.y -= 2e-5;
      p.vx += 0.01;
      p.vy -= 0.02;
    }
    m.rod().set_node_state(st, i, p);
    const fe::PlanarNode q = m.rod().planar_nodes(st)[static_cast<size_t>(i)];
    EXPECT_NEAR(q.angle, p.angle, 1e-15) << i;
    EXPECT_NEAR(q.angular_velocity, p.angular_velocity, 1e-12) << i;
    EXPECT_NEAR(q.x, p.x, 1e-16) << i;
    EXPECT_NEAR(q.y, p.y, 1e-16) << i;
    EXPECT_NEAR(q.vx, p.vx, 1e-13) << i;
    EXPECT_NEAR(q.vy, p.vy, 1e-13) << i;
  }
}

}  // namespace
}  // namespace flexcrank::simbody

namespace flexcrank::simbody {
namespace {

TEST(CorotationalSliderCrank, RigidFrameOutputsAgreeWithTheirDefinitions) {
  // On a deformed state (0.01 s from the rigid start): D_B from the chords
  // equals x_B minus its rigid position (their difference is rounding, 0.3 m
  // x 1e-16), B's rigid-frame displacement is (D_B cos phi, D_B sin phi)
  // (B on the X axis), node 0 does not move from A, and the midspan
  // deflection in the rigid frame differs from the one from the chord by
  // the chord's own offset there, v_B / 2 (2e-7 m), up to second order
  // (|v_B| |v| / L ~ 1e-13 m; measured 6e-14).
  const model::MechanismSpec s = seed();
  const CorotationalSliderCrank m(model::make_section(s), corotational_options(s));
  const CorotationalSliderCrank::Sample x = m.sample(integrate_to(m, m.rest_state(0), {0.01}, 1e-10).back());
  const double phi = std::asin(s.lambda() * std::sin(x.theta));
  const double rigid = s.r * std::cos(x.theta) + s.L * std::cos(phi);
  EXPECT_GT(std::abs(x.D_B), 1e-8);
  EXPECT_NEAR(x.D_B, x.slider_x - rigid, 1e-15);
  EXPECT_NEAR(x.node_displacement.back()[0], x.D_B * std::cos(phi), 1e-15);
  EXPECT_NEAR(x.node_displacement.back()[1], x.D_B * std::sin(phi), 1e-15);
  EXPECT_EQ(x.node_displacement.front()[0], 0.0);
  const double vB = x.node_displacement.back()[1];
  EXPECT_NEAR(x.midspan_deflection_rigid - x.midspan_deflection, vB / 2, 1e-12);
  EXPECT_NEAR(x.rod_angle, -phi, 1e-2);
}

}  // namespace
}  // namespace flexcrank::simbody

namespace flexcrank::simbody {
namespace {

TEST(CorotationalSliderCrank, IndependentCoordinatesRoundTripOnTheConstraints) {
  // A deformed, moving state (a transient from the rigid start, with a
  // slider body) at crank angle 1.1 rad: state_at(theta, independent_state)
  // gives the same node positions and velocities and stays on the
  // constraints; the rest state's coordinates are zero.
  model::MechanismSpec spec = seed();
  spec.slider_mass = 0.05;
  for (const bool motor : {false, true}) {
    model::MechanismSpec s = spec;
    if (motor) {
      s.motor = {true, 20, 2 * s.Omega, 0.05};
    }
    const CorotationalSliderCrank m(model::make_section(s), corotational_options(s));
    ASSERT_EQ(m.independent_size(), 2 * (3 * m.rod().nodes() - 3) + (motor ? 1 : 0));
    const ::Eigen::VectorXd rest = m.independent_state(m.rest_state(0.7 / s.Omega));
    EXPECT_LT(rest.head(rest.size() - (motor ? 1 : 0)).cwiseAbs().maxCoeff(), 1e-13) << motor;
    const std::vector<State> run = integrate_to(m, m.initial_state(), {1.1 / s.Omega}, 1e-10);
    const State& a = run.back();
    const double theta = m.crank().getOneQ(a, 0);
    const ::Eigen::VectorXd z = m.independent_state(a);
    EXPECT_GT(z.head(3 * m.rod().nodes() - 3).cwiseAbs().maxCoeff(), 1e-6);  // deformed
    const State b = m.state_at(theta, z);
    EXPECT_LT(b.getQErr().normInf(), 1e-15);
    EXPECT_LT(b.getUErr().normInf(), 1e-12);
    const std::vector<fe::PlanarNode> p = m.rod().planar_nodes(a), q = m.rod().planar_nodes(b);
    for (size_t i = 0; i < p.size(); ++i) {
      // B's v follows from u_B (the slider axis): equal to the transient's
      // constraint tolerance (1e-4 accuracy, integrators.h).
      EXPECT_NEAR(q[i].x, p[i].x, 1e-12) << i;
      EXPECT_NEAR(q[i].y, p[i].y, 1e-11) << i;
      EXPECT_NEAR(q[i].angle, p[i].angle, 1e-13) << i;
      EXPECT_NEAR(q[i].vx, p[i].vx, 1e-9) << i;
      EXPECT_NEAR(q[i].vy, p[i].vy, 1e-9) << i;
      EXPECT_NEAR(q[i].angular_velocity, p[i].angular_velocity, 1e-9) << i;
    }
    EXPECT_LT((m.independent_state(b) - z).cwiseAbs().maxCoeff(), 1e-9);
    EXPECT_THROW(m.state_at(0, ::Eigen::VectorXd::Zero(3)), std::invalid_argument);
  }
}

}  // namespace
}  // namespace flexcrank::simbody
