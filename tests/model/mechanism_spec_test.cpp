// model::equation_size against the size of the model it describes (exact
// without reduction, a lower bound with it).
#include <gtest/gtest.h>

#include "flexcrank/model/model_loader.h"

namespace flexcrank::model {
namespace {

TEST(MechanismSpec, EquationSizeIsThePeriodicModelsSizeOrALowerBound) {
  MechanismSpec s = load_model(std::string(FLEXCRANK_MODELS_DIR) + "/fung_chen_1997.urdf");
  for (fe::BoundaryCondition bc : {fe::BoundaryCondition::slider, fe::BoundaryCondition::pinned}) {
    for (int n : {1, 4, 7}) {
      for (int modes : {0, 1, 2}) {
        s.bc = bc;
        s.elements = n;
        s.modes = modes;
        const int size = make_periodic_model(s).size();
        if (modes == 0) {
          EXPECT_EQ(equation_size(s), size) << fe::to_string(bc) << ", " << n << " elements";
        } else {  // a lower bound: the load statics come on top
          EXPECT_LE(equation_size(s), size) << fe::to_string(bc) << ", " << n << " elements, " << modes << " modes";
          EXPECT_GE(equation_size(s), modes) << fe::to_string(bc) << ", " << n << " elements";
        }
      }
    }
  }
}

}  // namespace
}  // namespace flexcrank::model
