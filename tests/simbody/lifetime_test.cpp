// The Simbody systems that keep a reference to their model refuse a
// temporary; the mechanism whose forces hold a reference to it is neither
// copyable nor movable. Checked at compile time: a failure stops the build
// of simbody_test.
#include <type_traits>
#include <utility>

#include "flexcrank/simbody/consistent_slider_crank.h"
#include "flexcrank/simbody/node_body_slider_crank.h"
#include "flexcrank/simbody/planar_slider_crank.h"

namespace flexcrank::simbody {
namespace {

using mechanism::PeriodicModel;

static_assert(std::is_constructible_v<ConsistentSliderCrank, const PeriodicModel&, double>);
static_assert(!std::is_constructible_v<ConsistentSliderCrank, PeriodicModel, double>);
static_assert(std::is_constructible_v<NodeBodySliderCrank, const PeriodicModel&, double>);
static_assert(!std::is_constructible_v<NodeBodySliderCrank, PeriodicModel, double>);
static_assert(!std::is_constructible_v<NodeBodySliderCrank, SimTK::MultibodySystem&, SimTK::SimbodyMatterSubsystem&,
                                       SimTK::GeneralForceSubsystem&, PeriodicModel, double>);

template <class T, class = void>
struct MakesSystemFrom : std::false_type {};
template <class T>
struct MakesSystemFrom<T, std::void_t<decltype(make_slider_crank_system(std::declval<T>(), 1.0))>> : std::true_type {};
static_assert(MakesSystemFrom<const PeriodicModel&>::value);
static_assert(!MakesSystemFrom<PeriodicModel>::value);

static_assert(!std::is_copy_constructible_v<PlanarSliderCrank>);
static_assert(!std::is_move_constructible_v<PlanarSliderCrank>);
static_assert(!std::is_copy_assignable_v<PlanarSliderCrank>);
static_assert(!std::is_move_assignable_v<PlanarSliderCrank>);
static_assert(!std::is_copy_constructible_v<SliderCrankSystem>);

}  // namespace
}  // namespace flexcrank::simbody
