#pragma once
/// @file
/// The flexible slider-crank as a planar mechanism (PlanarMechanism of a
/// spec with model::planar_slider_crank's joints: crank_drive from the
/// root to the crank at the origin, crank_pin from the crank to the
/// flexible link rod at (r, 0), the rod's end on the X axis, through a
/// slider link on the joint slider_guide or directly), seen as a
/// FlexibleSliderCrank: the system `corotational` runs. Its drive is on
/// crank_drive: a prescribed speed or a motor (whose initial speed is the
/// drive's speed); the piston's gas table and friction are the guide's
/// effort table and friction coefficient.

#include <Simbody.h>

#include "flexcrank/fe/beam_section.h"
#include "flexcrank/model/planar_mechanism.h"
#include "flexcrank/simbody/flexible_slider_crank.h"
#include "flexcrank/simbody/planar_mechanism.h"
#include "flexcrank/simbody/slider_crank_sample.h"

namespace flexcrank::simbody {

class PlanarSliderCrank final : public FlexibleSliderCrank {
 public:
  /// @throws model::InputError for a spec without the slider-crank's
  /// joints (model::slider_crank_joints), with its drive on another joint
  /// or with no speed to start from, or one Simbody cannot take.
  explicit PlanarSliderCrank(model::PlanarMechanismSpec spec);

  const PlanarMechanism& mechanism() const { return m_; }

  const SimTK::MultibodySystem& system() const override { return m_.system(); }
  const SimTK::SimbodyMatterSubsystem& matter() const override { return m_.matter(); }
  const CorotationalBeam& rod() const override { return *m_.beams()[beam_]; }
  const SimTK::MobilizedBody& crank() const override { return *crank_; }
  const SimTK::MobilizedBody* slider() const override { return slider_; }
  /// The slider's q is its travel from slider_guide's origin on the X axis.
  double slider_origin() const override { return origin_; }
  /// The planar mechanism's own start (PlanarMechanism::assembled_state):
  /// the file's pose assembled, at theta = 0, the rod straight and moving
  /// rigidly, the speeds the drive's: the rigid start of the base class to
  /// 1e-12, and the start of `mechanism`'s runs on the same file.
  SimTK::State initial_state() const override { return m_.assembled_state(); }

  /// The crank's joint crank_drive and the torque its drive applies, the
  /// rest set_rod_outputs'.
  Sample sample(const SimTK::State& s) const override;
  double mechanical_energy(const SimTK::State& s) const override { return m_.mechanical_energy(s); }
  /// PlanarMechanism::work's drive + effort - damping - friction - structural.
  double net_work(const SimTK::State& s) const override;
  /// PlanarMechanism::powers': |drive| + |effort| + damping + friction + structural.
  double gross_power(const SimTK::State& s) const override;

 private:
  PlanarMechanism m_;
  size_t beam_ = 0, crank_joint_ = 0;  // the rod's index in m_.beams(), crank_drive's in the spec's joints
  const SimTK::MobilizedBody* crank_ = nullptr;
  const SimTK::MobilizedBody* slider_ = nullptr;
  double origin_ = 0;
  fe::BeamSection section_;
  RodOutputs outputs_;
};

}  // namespace flexcrank::simbody
