#pragma once
// A rigid slider-crank under gravity 9.81 m/s^2 for `flexcrank mechanism`:
// crank 0.05 m (0.5 kg) turned at 30 rad/s, rod 0.2 m (0.4 kg), piston
// 0.3 kg on a guide along x whose friction is 0.5 N plus 0.3 of its normal
// force, regularised at 0.01 m/s. The rod is rigid, so the normal force is
// the guide's reaction (it needs the accelerations).

#include <string>

namespace flexcrank::testing {

inline std::string rigid_slider_crank_xml() {
  return "<robot name='sc'><link name='world'/><gravity g='9.81'/><link name='crank'><inertial><origin "
         "xyz='0.025 0 0'/><mass value='0.5'/><inertia ixx='0' ixy='0' ixz='0' iyy='0' iyz='0' izz='1e-4'/>"
         "</inertial></link><joint name='drive' type='continuous'><parent link='world'/><child link='crank'/><axis "
         "xyz='0 0 1'/><drive speed='30'/></joint><link name='rod'><inertial><origin xyz='0.1 0 0'/><mass "
         "value='0.4'/><inertia ixx='0' ixy='0' ixz='0' iyy='0' iyz='0' izz='2e-3'/></inertial></link>"
         "<joint name='big_end' type='continuous'><parent link='crank'/><child link='rod'/><origin xyz='0.05 0 0'/>"
         "<axis xyz='0 0 1'/></joint><link name='piston'><inertial><mass value='0.3'/><inertia ixx='0' ixy='0' "
         "ixz='0' iyy='0' iyz='0' izz='0'/></inertial></link><joint name='guide' type='prismatic'><parent "
         "link='world'/><child link='piston'/><origin xyz='0.25 0 0'/><axis xyz='1 0 0'/><limit lower='-1' "
         "upper='1' effort='0' velocity='0'/><dynamics friction='0.5' friction_coefficient='0.3' "
         "friction_speed='0.01'/></joint><loop_joint name='wrist' type='pin' link1='rod' point1='0.2 0' "
         "link2='piston' point2='0 0'/></robot>";
}

}  // namespace flexcrank::testing
