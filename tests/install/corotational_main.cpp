// Downstream use of the installed corotational beam, from its headers only:
// the slider-crank that `flexcrank corotational` runs, from a state (here
// the rigid start through the state file's text), a transient of 0.01 s,
// the midspan deflection at its end.
#include <cstdio>

#include "flexcrank/model/model_loader.h"
#include "flexcrank/model/planar_mechanism.h"
#include "flexcrank/model/state_file.h"
#include "flexcrank/simbody/corotational_run.h"
#include "flexcrank/simbody/corotational_start.h"
#include "flexcrank/simbody/planar_slider_crank.h"
int main(int, char** argv) {
  using namespace flexcrank;
  const model::MechanismSpec spec = model::load_model(argv[1]);
  const simbody::PlanarSliderCrank m(model::planar_slider_crank(spec, "slider_crank"));
  const std::string file = model::format_start(simbody::start_of(m, m.initial_state()));
  simbody::TransientOptions o;
  o.t_end = 0.01;
  o.dt = 0.001;
  const simbody::TransientRun run =
      simbody::run_transient(m, simbody::state_from(m, model::parse_start(file, "start.csv")), o);
  if (run.status != simbody::CorotationalRun::Status::ok) return 3;
  std::printf("%.6e\n", run.history.back().midspan_deflection);
}
