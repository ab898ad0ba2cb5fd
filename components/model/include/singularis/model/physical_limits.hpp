// The physical ranges a robot arm's description must lie in, with their reasons. The URDF loader
// refuses a file outside them (file:line, the field, the value and the range), so that `model`,
// `plant`, `sim`, `validate` and `deploy` all refuse it before anything runs, and the plant checks
// the bodies it is given against the same ranges (a model built in code, a payload added), so
// that nothing absurd reaches ODE (whose internal checks would end the process).
//
// The ranges are deliberately wide: every real arm is far inside them (the PUMA 560 and the UR5e
// of deploy/robots by two to four orders of magnitude); what they refuse is a typo or an attack
// (a link of 1e30 kg, a centre of mass at infinity).
#pragma once

namespace singularis::physical {

// Link mass, kg: a gram cannot carry a joint; the heaviest link of the largest industrial arms
// (KUKA KR 1000 titan, 4.7 t in all) is below 10 t.
inline constexpr double kMinLinkMass = 1e-3;
inline constexpr double kMaxLinkMass = 1e4;
// A body of the plant is a link plus what is fixed to it (tool frames, a payload of at most
// kMaxPayload): at most twice the heaviest link.
inline constexpr double kMaxBodyMass = 2e4;
inline constexpr double kMaxPayload = 1e3;
// Radius of gyration sqrt(I / m) about every principal axis, m: at most 10 m (no arm link is that
// large; it bounds each moment by m * 100 m^2), at least 0.1 mm (a body thinner than that about
// an axis is a line, which ODE cannot integrate stably at 1 kHz).
inline constexpr double kMinGyrationRadius = 1e-4;
inline constexpr double kMaxGyrationRadius = 10.0;
// Every offset (a joint's origin, a centre of mass), per coordinate, m: an arm reaches a few
// metres; a frame 10 m from its parent is not part of one.
inline constexpr double kMaxOffset = 10.0;
// Revolute joint limits, rad: at most 16 turns either way (cable-wrapped multi-turn joints reach
// two).
inline constexpr double kMaxJointAngle = 100.0;
// Joint effort, N m: the base joints of the largest arms deliver a few 1e4 N m.
inline constexpr double kMaxEffort = 1e5;
// Joint velocity limit, rad/s: arm joints turn at 1-10 rad/s; 100 rad/s is 950 rpm at the link.
inline constexpr double kMaxJointVelocity = 100.0;
// Transmission |G|: direct drive is 1, harmonic and cycloidal drives reach 200, worm gears 1000.
inline constexpr double kMinGearRatio = 0.1;
inline constexpr double kMaxGearRatio = 1e4;
// Motor data, motor side: rotor inertia (a 10 kW servo's rotor is about 1e-2 kg m^2), viscous
// friction (N m s/rad) and Coulomb friction (N m), each far above any servo motor's.
inline constexpr double kMaxRotorInertia = 1.0;
inline constexpr double kMaxMotorViscous = 10.0;
inline constexpr double kMaxMotorCoulomb = 1e3;

}  // namespace singularis::physical
