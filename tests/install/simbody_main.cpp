// Downstream use of the installed Simbody plugin (README "Simbody users"):
// the node-body rod in the caller's own system, one period, the crank torque.
#include <Simbody.h>
#include <cstdio>
#include "flexcrank/model/model_loader.h"
#include "flexcrank/simbody/node_body_slider_crank.h"
int main(int, char** argv) {
  auto spec = flexcrank::model::load_model(argv[1]);
  spec.mass = flexcrank::fe::MassModel::lumped;
  auto model = flexcrank::model::make_periodic_model(spec);
  SimTK::MultibodySystem system;
  SimTK::SimbodyMatterSubsystem matter(system);
  SimTK::GeneralForceSubsystem forces(system);
  flexcrank::simbody::NodeBodySliderCrank rod(system, matter, forces, model, spec.Omega);
  system.realizeTopology();
  SimTK::CPodesIntegrator integ(system, SimTK::CPodes::BDF, SimTK::CPodes::Newton);
  integ.setAccuracy(1e-8);
  integ.setConstraintTolerance(1e-12);
  integ.setInternalStepLimit(100000);
  SimTK::TimeStepper ts(system, integ);
  ts.initialize(rod.rest_state());
  ts.stepTo(rod.period() * 1.125);  // theta = 45 degrees, second period
  SimTK::State s = integ.getState();
  system.realize(s, SimTK::Stage::Acceleration);
  std::printf("%.4f\n", rod.crank_torque(s));
}
