// strapcal host — the host side of overload (sc/params.h, "Overload"): a sensor's bias shifts
// after a saturated input and relaxes; the firmware flags the samples of overload_hold_s after
// one. The fit and `strapcal inspect` flag the rests that begin within that hold after a
// saturated sample of either triad (the detector's acc_saturated / gyr_saturated) and the fit
// leaves those samples out of the poses.
#pragma once

#include <cstddef>
#include <vector>

#include "fit/detect.hpp"
#include "io/session.hpp"

namespace sc::fit {

struct OverloadRest {
  std::size_t index = 0;  // into Detection::statics
  double since_s = 0;     // from the last saturated sample to the rest's first sample
  std::size_t clear = 0;  // first sample of the rest at or after the hold (== last: none)
};

// The rests of det whose first sample lies less than hold_s after a saturated sample (or that
// contain one), in order. hold_s <= 0: none.
std::vector<OverloadRest> rests_in_overload_hold(const Session &s, const Detection &det,
                                                 double hold_s);

}  // namespace sc::fit
