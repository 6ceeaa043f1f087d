#pragma once
// The estimator component: DR, EKF and PF of one vehicle over DDS (thin wrapper of
// FusionEstimator; conversions in conversions.hpp).

#include <memory>

#include "sbnav/runtime/component.hpp"

namespace sbnav::estimator {

std::unique_ptr<rt::Component> make_estimator_component();

}  // namespace sbnav::estimator
