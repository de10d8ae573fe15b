// The flexible rod inside your own Simbody system (README "Simbody users"):
// your MultibodySystem, the plugin's slider-crank with the Timoshenko rod as
// node bodies, your own forces (here gravity and a gas-spring piston load on
// the slider), your integrator. Prints a period of the rod's deflection and
// the crank torque the motor must supply.
//   ./build/bin/flexible_rod_in_your_system models/fung_chen_1997.urdf
#include <cstdio>

#include <Simbody.h>

#include "flexcrank/model/model_loader.h"
#include "flexcrank/simbody/node_body_slider_crank.h"

int main(int argc, char** argv) {
  if (argc != 2) return std::fprintf(stderr, "usage: flexible_rod_in_your_system MODEL.urdf\n"), 2;
  using namespace SimTK;
  flexcrank::model::MechanismSpec spec = flexcrank::model::load_model(argv[1]);
  spec.mass = flexcrank::fe::MassModel::lumped;  // node bodies carry the lumped masses
  spec.slider_mass = 0.2;                        // [kg], a Simbody body on the slider axis
  const flexcrank::mechanism::PeriodicModel rod_model = flexcrank::model::make_periodic_model(spec);

  MultibodySystem system;  // yours
  SimbodyMatterSubsystem matter(system);
  GeneralForceSubsystem forces(system);
  const flexcrank::simbody::NodeBodySliderCrank rod(system, matter, forces, rod_model, spec.Omega);
  Force::Gravity(forces, matter, -YAxis, 9.81);  // your forces act on the rod's bodies too
  Force::TwoPointLinearSpring(forces, matter.Ground(), Vec3(0), rod.slider_body(), Vec3(0), 2e3, 0.25);
  system.realizeTopology();

  CPodesIntegrator integ(system, CPodes::BDF, CPodes::Newton);
  integ.setAccuracy(1e-8);
  integ.setConstraintTolerance(1e-12);  // constraint errors are absolute [m]; deflections ~1e-6 m
  integ.setInternalStepLimit(100000);
  TimeStepper ts(system, integ);
  ts.initialize(rod.rest_state());
  const double T = rod.period();
  const int mid = rod_model.mid_node();
  std::printf("%8s %16s %14s %14s\n", "theta", "v_mid [m]", "D_B [m]", "torque [N m]");
  for (int i = 0; i <= 16; ++i) {
    ts.stepTo(2 * T + T * i / 16);  // the third period: the start-up transient has died out
    State s = integ.getState();
    system.realize(s, Stage::Acceleration);
    ::Eigen::VectorXd q, qd;  // SimTK has a class Eigen too
    rod.nodal_state(s, q, qd);
    std::printf("%8.3f %16.6e %14.6e %14.6f\n", spec.Omega * s.getTime() - 4 * Pi, q(flexcrank::fe::RodMesh::v(mid)),
                rod.slider_displacement(s), rod.crank_torque(s));
  }
  return 0;
}
