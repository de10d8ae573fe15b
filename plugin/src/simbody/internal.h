#pragma once
// Pieces shared by the Simbody representations of the slider-crank
// (not installed: implementation detail of plugin/simbody).

#include <Simbody.h>

#include "flexcrank/mechanism/slider_crank_kinematics.h"

namespace flexcrank::simbody::internal {

using namespace SimTK;

// Prescribes the rod frame's angle relative to the crank, -phi(t) - theta(t),
// so that its absolute angle is -phi(t) (MODEL.md's e_i = (cos phi, -sin phi)).
class RodFrameMotion : public Motion::Custom::Implementation {
 public:
  RodFrameMotion(const mechanism::SliderCrankKinematics& k, double Omega) : k_(k), Omega_(Omega) {}
  Motion::Custom::Implementation* clone() const override { return new RodFrameMotion(*this); }
  Motion::Level getLevel(const State&) const override { return Motion::Position; }
  void calcPrescribedPosition(const State& s, int nq, Real* q) const override {
    check(nq);
    const double th = Omega_ * s.getTime();
    q[0] = -k_.exact(th).phi - th;
  }
  void calcPrescribedPositionDot(const State& s, int nq, Real* qdot) const override {
    check(nq);
    qdot[0] = -Omega_ * (k_.exact(Omega_ * s.getTime()).phi1 + 1.0);
  }
  void calcPrescribedPositionDotDot(const State& s, int nq, Real* qdotdot) const override {
    check(nq);
    qdotdot[0] = -Omega_ * Omega_ * k_.exact(Omega_ * s.getTime()).phi2;
  }

 private:
  static void check(int nq) {
    if (nq != 1) throw std::logic_error("RodFrameMotion: expected one q");
  }
  mechanism::SliderCrankKinematics k_;
  double Omega_;
};

/// Ground -Pin(Motion::Steady Omega)-> crank -Pin at A (prescribed -phi - theta)-> rod
/// frame, both massless (their motion is prescribed). Returns the rod frame.
inline MobilizedBody add_crank_and_rod_frame(SimbodyMatterSubsystem& matter,
                                             const mechanism::SliderCrankKinematics& k, double Omega) {
  Body::Rigid massless(MassProperties(0, Vec3(0), Inertia(0)));
  MobilizedBody::Pin crank(matter.Ground(), Transform(), massless, Transform());
  Motion::Steady(crank, Omega);
  MobilizedBody::Pin frame(crank, Transform(Vec3(k.r(), 0, 0)), massless, Transform());
  Motion::Custom(frame, new RodFrameMotion(k, Omega));
  return frame;
}

}  // namespace flexcrank::simbody::internal
