#pragma once
// A four-bar model file for `flexcrank mechanism`, for the tests: any link
// lengths, drawn closed at crank angle 0 on the branch above the ground
// link, uniform links of 1 kg, the crank driven at 10 rad/s.

#include <cmath>
#include <sstream>
#include <string>

namespace flexcrank::testing {

/// Crank a, coupler b, rocker c, ground d [m]; the coupler's pin sits at
/// coupler_scale * b (1: the loop closes as drawn). Needs d > a and a
/// triangle (a pin at distance d - a, b, c) that closes.
inline std::string four_bar_xml(double a, double b, double c, double d, double coupler_scale = 1) {
  const double x = (b * b - c * c - a * a + d * d) / (2 * (d - a)), y = std::sqrt(c * c - (x - d) * (x - d));
  std::ostringstream os;
  os.precision(17);
  auto link = [&os](const char* name, double length) {
    os << "<link name='" << name << "'><inertial><origin xyz='" << length / 2 << " 0 0'/><mass value='1'/>"
       << "<inertia ixx='0' ixy='0' ixz='0' iyy='0' iyz='0' izz='" << length * length / 12 << "'/></inertial></link>";
  };
  os << "<robot name='four_bar'><link name='ground'/>";
  link("crank", a);
  link("coupler", b);
  link("rocker", c);
  os << "<joint name='drive' type='continuous'><parent link='ground'/><child link='crank'/><axis xyz='0 0 1'/>"
     << "<drive speed='10'/></joint>"
     << "<joint name='knee' type='continuous'><parent link='crank'/><child link='coupler'/><origin xyz='" << a
     << " 0 0' rpy='0 0 " << std::atan2(y, x - a) << "'/><axis xyz='0 0 1'/></joint>"
     << "<joint name='rocker' type='continuous'><parent link='ground'/><child link='rocker'/><origin xyz='" << d
     << " 0 0' rpy='0 0 " << std::atan2(y, x - d) << "'/><axis xyz='0 0 1'/></joint>"
     << "<loop_joint name='close' type='pin' link1='rocker' point1='" << c << " 0' link2='coupler' point2='"
     << b * coupler_scale << " 0'/></robot>";
  return os.str();
}

}  // namespace flexcrank::testing
