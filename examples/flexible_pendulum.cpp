// A flexible pendulum from the same corotational beam: a steel
// strip pinned to Ground, a 0.5 kg bob welded to its tip, gravity, released
// 70 degrees from hanging. Prints the bob's path and the largest bending
// moment; writes an animated SVG of the swing.
//   ./build/bin/flexible_pendulum [pendulum.svg]
#include <cmath>
#include <cstdio>
#include <fstream>

#include <Simbody.h>

#include "flexcrank/simbody/corotational_beam.h"
#include "svg_chart.h"

int main(int argc, char** argv) {
  using namespace SimTK;
  MultibodySystem system;
  SimbodyMatterSubsystem matter(system);
  GeneralForceSubsystem forces(system);
  Force::Gravity(forces, matter, -YAxis, 9.81);
  const flexcrank::fe::BeamSection strip(2.0684e11, 0.3, 0.85, 7747.96, 1.6129e-4,
                                         1.35492e-10);  // the seed's rod (docs/model.md)
  const int n = 4;                                      // 3-node elements (the default): 9 node bodies
  const flexcrank::simbody::CorotationalBeam beam(matter, forces, strip, 0.5, n, matter.Ground(), Vec3(0),
                                                  flexcrank::simbody::BeamAttachment::pin, -Pi / 2, 1e-4);
  MobilizedBody::Weld(matter.updMobilizedBody(beam.last_node().getMobilizedBodyIndex()), Transform(),
                      Body::Rigid(MassProperties(0.5, Vec3(0), Inertia(1e-5))), Transform());
  system.realizeTopology();
  State s = system.getDefaultState();
  beam.node(0).setOneQ(s, 0, 70 * Pi / 180);  // released from rest, 70 degrees up
  beam.set_rigid(s);

  CPodesIntegrator integ(system, CPodes::BDF, CPodes::Newton);
  integ.setAccuracy(1e-7);
  integ.setInternalStepLimit(100000);
  TimeStepper ts(system, integ);
  ts.initialize(s);
  std::vector<flexcrank::chart::MechanismFrame> frames;
  std::printf("%6s %10s %10s %16s\n", "t [s]", "bob x", "bob y", "max |M| [N m]");
  for (int i = 0; i <= 150; ++i) {
    ts.stepTo(0.01 * i);
    const State& st = integ.getState();
    flexcrank::chart::MechanismFrame f;  // pivot at the origin, then the other nodes
    for (int k = 1; k < beam.nodes(); ++k) {
      const Vec3 p = beam.node(k).getBodyOriginLocation(st);
      f.nodes.emplace_back(p[0], p[1]);
    }
    frames.push_back(f);
    double M = 0;
    for (const auto& r : beam.resultants(st)) M = std::max({M, std::abs(r.M_a), std::abs(r.M_b)});
    if (i % 15 == 0)
      std::printf("%6.2f %10.5f %10.5f %16.6f\n", st.getTime(), f.nodes.back().first, f.nodes.back().second, M);
  }
  if (argc > 1) {
    std::ofstream(argv[1]) << flexcrank::chart::svg_mechanism_animation(
        "Flexible pendulum: corotational Timoshenko beam (4 3-node elements, 9 node bodies) with a 0.5 kg bob", frames,
        1.5, "flexcrank::simbody::CorotationalBeam in a plain Simbody system; real time, 1.5 s", false);
  }
  return 0;
}
