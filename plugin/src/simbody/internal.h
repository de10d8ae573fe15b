#pragma once
// Pieces shared by the Simbody representations of the slider-crank
// (not installed: implementation detail of plugin/simbody).

#include <cmath>
#include <vector>

#include <Simbody.h>

#include "flexcrank/mechanism/slider_crank_kinematics.h"

namespace flexcrank::simbody::internal {

using namespace SimTK;

// Prescribes the rod frame's angle relative to the crank, -phi(t) - theta(t),
// so that its absolute angle is -phi(t) (the rod frame's e_i = (cos phi, -sin phi)).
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

/// Prescribes the rigid slider position x_B(t) = r cos(theta) + L cos(phi)
/// on a Slider along Ground's X: the frame in which the slider body's
/// coordinate is its displacement D = x_s - x_B, as small as the rod's
/// deformation (an absolute coordinate x_s ~ L would put its rounding,
/// ~1e-17 m, into u_B at the level of its error tolerance and make CPodes
/// fail its error test).
class RigidSliderMotion : public Motion::Custom::Implementation {
 public:
  RigidSliderMotion(const mechanism::SliderCrankKinematics& k, double Omega) : k_(k), Omega_(Omega) {}
  Motion::Custom::Implementation* clone() const override { return new RigidSliderMotion(*this); }
  Motion::Level getLevel(const State&) const override { return Motion::Position; }
  void calcPrescribedPosition(const State& s, int, Real* q) const override {
    q[0] = k_.exact(Omega_ * s.getTime()).x_B;
  }
  void calcPrescribedPositionDot(const State& s, int, Real* qdot) const override {
    const double th = Omega_ * s.getTime();
    const mechanism::RigidMotion m = k_.exact(th);
    qdot[0] = -Omega_ * (k_.r() * std::sin(th) + k_.L() * std::sin(m.phi) * m.phi1);
  }
  void calcPrescribedPositionDotDot(const State& s, int, Real* qdotdot) const override {
    qdotdot[0] = Omega_ * Omega_ * k_.exact(Omega_ * s.getTime()).x_B2;
  }

 private:
  mechanism::SliderCrankKinematics k_;
  double Omega_;
};

/// Preallocated work space of a force element, kept in a lazy cache entry of
/// the force subsystem so that calcForce never allocates and two States of
/// one System never share it.
template <class Scratch>
class ScratchSpace {
 public:
  explicit ScratchSpace(Scratch prototype) : prototype_(std::move(prototype)) {}
  void allocate(const Subsystem& forces, State& s) const {
    index_ = forces.allocateLazyCacheEntry(s, Stage::Topology, new Value<Scratch>(prototype_));
  }
  Scratch& get(const Subsystem& forces, const State& s) const {
    return Value<Scratch>::updDowncast(forces.updCacheEntry(s, index_)).upd();
  }

 private:
  Scratch prototype_;
  mutable CacheEntryIndex index_;
};

/// One constrained generalized coordinate that the rod end depends on:
/// u_B = sum a_u q, v_B = sum a_v q over these entries.
struct EndCoordinate {
  MobilizedBody mobod;
  int which;  ///< q index in the mobilizer (u = qdot for the mobilizers used)
  double a_u, a_v;
};

/// The rod end's constraints (docs/model.md), one custom
/// time-dependent Constraint with exact pverr and paerr:
///   [slider end] g = v_B cos(phi) - u_B sin(phi) = 0
///   [slider body] D - u_B cos(phi) - v_B sin(phi) = 0  (D = x_s - x_B(t))
/// in this order, each only when asked for. u_B, v_B are linear in the
/// entries' q (one Planar mobilizer's x, y for the node bodies; the carriers'
/// p = R^T q for the mass-orthonormal representation).
class RodEndConstraint : public Constraint::Custom::Implementation {
 public:
  RodEndConstraint(SimbodyMatterSubsystem& matter, const std::vector<EndCoordinate>& end, bool slider_end,
                   const MobilizedBody* slider_body, const mechanism::SliderCrankKinematics& k, double Omega);
  Implementation* clone() const override { return new RodEndConstraint(*this); }
  void calcPositionErrors(const State& s, const Array_<Transform, ConstrainedBodyIndex>&,
                          const Array_<Real, ConstrainedQIndex>& q, Array_<Real>& perr) const override;
  void calcPositionDotErrors(const State& s, const Array_<SpatialVec, ConstrainedBodyIndex>&,
                             const Array_<Real, ConstrainedQIndex>& qdot, Array_<Real>& pverr) const override;
  void calcPositionDotDotErrors(const State& s, const Array_<SpatialVec, ConstrainedBodyIndex>&,
                                const Array_<Real, ConstrainedQIndex>& qdotdot, Array_<Real>& paerr) const override;
  void addInPositionConstraintForces(const State& s, const Array_<Real>& lambda,
                                     Array_<SpatialVec, ConstrainedBodyIndex>&,
                                     Array_<Real, ConstrainedQIndex>& qForces) const override;

 private:
  struct Entry {
    ConstrainedMobilizerIndex cm;
    MobilizerQIndex which;
    double a_u, a_v;
  };
  // Level 0, 1, 2: q, qdot, qdotdot of u_B, v_B, x_s.
  template <class Get>
  void end_values(Get get, double& u, double& v, double& x) const;
  void errors(int level, double u[3], double v[3], double x[3], const State& s, Array_<Real>& err) const;

  mechanism::SliderCrankKinematics k_;
  double Omega_;
  bool slider_end_;
  std::vector<Entry> entries_;
  ConstrainedMobilizerIndex slider_;  ///< invalid without a slider body
};

}  // namespace flexcrank::simbody::internal
