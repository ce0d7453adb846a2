#pragma once

#include "adit/core/platform.hpp"

namespace adit::server {

/// Energy use of one platform, in state-of-charge units (a full battery is 1).
///
/// Used energy = per_metre x metres + per_second_moving x seconds moving + per_second_still x
/// seconds standing or hovering. A plan never draws the battery below `reserve`. The figures are
/// planning estimates from published specifications (see `quadruped()` and `aerial()`), not
/// measurements of a particular robot; a site with its own figures passes its own model.
/// A plain value; thread-safe to share.
struct EnergyModel {
  double per_metre{0.0};          ///< state of charge per metre travelled, >= 0
  double per_second_moving{0.0};  ///< state of charge per second moving, >= 0
  double per_second_still{0.0};   ///< state of charge per second standing / hovering, >= 0
  double reserve{0.0};            ///< state of charge never planned below, [0, 1)

  /// A Spot-like quadruped. Boston Dynamics' Spot specification: 605 Wh battery, 90 min
  /// typical runtime, 180 min standby, 1.6 m/s top speed. Standing: 1 / (180 min) per second
  /// (about 200 W); walking at the quadruped's 1 m/s planning speed
  /// (core::PlatformLimits::quadruped) adds the same again as a per-metre cost, 1 / 10,800 per
  /// metre (about 200 J/m), so that walking empties the battery in the quoted 90 min. Reserve
  /// 0.2: a fifth of the battery kept for detours and the walk home's uncertainty.
  [[nodiscard]] static EnergyModel quadruped();
  /// A small inspection drone for confined spaces (Flyability Elios 2: about 10 min of flight,
  /// Elios 3: up to 12.5 min; other small multirotors 10 to 20 min). A multirotor's power at
  /// inspection speeds (<= 2 m/s) is about its hover power, so moving and hovering both cost
  /// 1 / (12 min) per second and distance nothing extra. Reserve 0.3: a drone cannot stop
  /// where it is when the battery runs low, it has to fly back.
  [[nodiscard]] static EnergyModel aerial();
  /// quadruped() for kGround, aerial() for kAerial.
  [[nodiscard]] static EnergyModel for_platform(core::PlatformKind kind);

  /// Throws std::invalid_argument naming the first field that is not finite, negative, or (for
  /// `reserve`) not below 1.
  void validate() const;

  /// State of charge to travel `metres` at `speed_mps` (both > 0 where metres > 0).
  [[nodiscard]] double moving(double metres, double speed_mps) const;
  /// State of charge to stand or hover `seconds`.
  [[nodiscard]] double still(double seconds) const { return per_second_still * seconds; }
  /// State of charge for an inspection: `length_m` along the view plan at `speed_mps`, the rest
  /// of `duration_s` standing / hovering at the views.
  [[nodiscard]] double inspection(double length_m, double duration_s, double speed_mps) const;
};

}  // namespace adit::server
