#pragma once
// The estimator component: DR, EKF and PF of one vehicle over DDS (thin wrapper of
// FusionEstimator; conversions in conversions.hpp).

#include <memory>

#include "sbnav/runtime/dds/component.hpp"

namespace sbnav::estimator {

std::unique_ptr<runtime::dds::Component> make_estimator_component();

}  // namespace sbnav::estimator
