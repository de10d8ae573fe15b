// Any planar mechanism from its model file, in your own Simbody code: the
// bundled four-bar (models/four_bar.urdf) assembled from its file, then
// stepped with a Simbody integrator of our choice while we trace a point of
// the coupler (its coupler curve) and the crank torque the drive needs.
//   ./build/bin/four_bar_coupler_curve [models/four_bar.urdf]
#include <cmath>
#include <cstdio>
#include <string>

#include <Simbody.h>

#include "flexcrank/model/planar_mechanism.h"
#include "flexcrank/simbody/planar_mechanism.h"

int main(int argc, char** argv) {
  using namespace SimTK;
  const std::string file = argc > 1 ? argv[1] : "models/four_bar.urdf";
  try {
    const flexcrank::simbody::PlanarMechanism m(flexcrank::model::load_planar_mechanism(file));
    State s = m.assembled_state();  // loops closed, speeds consistent with the drive
    const MobilizedBody& coupler = m.body("coupler");
    const Vec3 tracer(0.175, 0.1, 0);  // a point of the coupler, off its line [m]
    RungeKuttaMersonIntegrator integ(m.system());
    integ.setAccuracy(1e-9);
    integ.setConstraintTolerance(1e-12);
    TimeStepper ts(m.system(), integ);
    ts.initialize(s);
    const double T = 2 * Pi / m.spec().drive.speed;
    double peak = 0, x_min = 1e9, x_max = -1e9;
    std::printf("%8s %10s %10s %12s\n", "theta", "x [m]", "y [m]", "torque [N m]");
    for (int i = 0; i <= 36; ++i) {
      if (i > 0) ts.stepTo(T * i / 36);
      const State& st = integ.getState();
      m.system().realize(st, Stage::Acceleration);
      const Vec3 p = coupler.findStationLocationInGround(st, tracer);
      const double torque = m.drive_force(st);
      peak = std::max(peak, std::abs(torque));
      x_min = std::min(x_min, p[0]);
      x_max = std::max(x_max, p[0]);
      if (i % 4 == 0) std::printf("%8.1f %10.5f %10.5f %12.5f\n", 10.0 * i, p[0], p[1], torque);
    }
    std::printf("coupler curve spans x %.5f .. %.5f m; peak crank torque %.5f N m\n", x_min, x_max, peak);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "four_bar_coupler_curve: %s\n", e.what());
    return 1;
  }
  return 0;
}
