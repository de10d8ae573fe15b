#pragma once
// A block of 2 kg on a frictional guide inclined at 30 degrees, under
// gravity 9.81 m/s^2, for `flexcrank mechanism`: Coulomb friction of
// coefficient 0.2 on the guide's normal force, regularised at 1e-5 m/s.

#include <string>

namespace flexcrank::testing {

inline std::string incline_xml() {
  return "<robot name='incline'><link name='world'/><gravity g='9.81'/><link name='block'><inertial><mass value='2'/>"
         "<inertia ixx='0' ixy='0' ixz='0' iyy='0' iyz='0' izz='0'/></inertial></link><joint name='guide' "
         "type='prismatic'><parent link='world'/><child link='block'/><axis xyz='0.8660254037844386 0.5 0'/><limit "
         "lower='-100' upper='100' effort='0' velocity='0'/><dynamics friction='0' friction_coefficient='0.2' "
         "friction_speed='1e-5'/></joint></robot>";
}

}  // namespace flexcrank::testing
