// Downstream use of the installed library: the README snippet.
#include <iostream>
#include "flexcrank/hb/steady_state.h"
#include "flexcrank/model/model_loader.h"
int main(int, char** argv) {
  auto spec = flexcrank::model::load_model(argv[1]);
  auto model = flexcrank::model::make_periodic_model(spec);  // M(t), C(t), K(t), F(t)
  flexcrank::hb::HarmonicBalance hb(model, flexcrank::mechanism::Kinematics::exact, 12);
  auto s = flexcrank::hb::solve_steady_state(hb, /*Omega=*/100.0, {});
  double A = s.hb.solution.amplitude()(model.dofs().find("v_3"));
  bool stable = s.floquet.stable;
  std::cout << A << " " << stable << "\n";
}
