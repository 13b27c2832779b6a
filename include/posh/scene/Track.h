#pragma once
// Recorded motion (MotionKind::Track): time-stamped positions, linear in between, and what a
// constant-velocity predictor may know of them at a given time.

#include <string>

#include "posh/scene/Scene.h"

namespace posh::scene {

/// Why a track motion is invalid ("" if it is not); `field` (if given) receives the offending
/// sub-field (".times[3]", ".points", ".present", ...).
std::string trackProblem(const MotionSpec& motion, std::string* field = nullptr);

/// Position at time t [s] (linear between samples, held before the first and after the last)
/// and, if `velocity` is given, the velocity of the segment containing t (zero outside).
Vec3 trackPosition(const MotionSpec& motion, double t, Vec3* velocity = nullptr);

/// Velocity a predictor has seen at t_now [s]: from the last two samples at or before t_now,
/// zero if fewer than two samples are that old.
Vec3 trackObservedVelocity(const MotionSpec& motion, double t_now);

/// Constant-velocity prediction for time t [s] made at t_now [s] from the samples at or before
/// t_now only: the last such sample moved on at trackObservedVelocity(). Before the first sample
/// the obstacle has not been seen: its first sample, standing still.
Vec3 trackPrediction(const MotionSpec& motion, double t_now, double t);

/// Fastest segment speed [m/s].
double trackMaxSpeed(const MotionSpec& motion);

}  // namespace posh::scene
