// Objects that keep a reference to their model refuse a temporary (it would
// dangle): checked at compile time; a failure stops the build of hb_test.
#include <type_traits>

#include "flexcrank/hb/harmonic_balance.h"

namespace flexcrank::hb {
namespace {

using mechanism::Kinematics;
using mechanism::PeriodicModel;

static_assert(std::is_constructible_v<HarmonicBalance, const PeriodicModel&, Kinematics, int>);
static_assert(!std::is_constructible_v<HarmonicBalance, PeriodicModel, Kinematics, int>);
static_assert(!std::is_constructible_v<HarmonicBalance, PeriodicModel&&, Kinematics, int>);
static_assert(std::is_constructible_v<mechanism::PeriodicModelAtSpeed, const PeriodicModel&, double, Kinematics>);
static_assert(!std::is_constructible_v<mechanism::PeriodicModelAtSpeed, PeriodicModel, double, Kinematics>);

}  // namespace
}  // namespace flexcrank::hb
