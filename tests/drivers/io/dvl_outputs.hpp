#pragma once
// A test fixture that receives what a DVL driver publishes: DvlVelocity, Attitude and Depth of
// auv1 in a private topic namespace, and its Health. Shared by the TCP (test_pd6_io.cpp) and
// serial (test_serial_io.cpp) tests.

#include <gtest/gtest.h>
#include <sbnav/msg/AttitudePubSubTypes.h>
#include <sbnav/msg/DepthPubSubTypes.h>
#include <sbnav/msg/DvlVelocityPubSubTypes.h>

#include <chrono>
#include <memory>
#include <string>

#include "io_test_util.hpp"

namespace sbnav::iotest {

class DvlOutputsTest : public ::testing::Test {
 protected:
  /// Call from SetUp(): the participant, named `participant`, and its readers.
  void open(const std::string& participant) {
    ns_ = private_namespace();
    p_ = std::make_unique<runtime::dds::Participant>(participant);
    health_ = std::make_unique<HealthWatch>(*p_);
    dvl_r_ = std::make_unique<runtime::dds::Reader<msg::DvlVelocity, msg::DvlVelocityPubSubType>>(
        *p_, runtime::dds::topic_name(ns_, "auv1", "dvl"),
        [this](const msg::DvlVelocity& m) { dvl_.push(m); });
    att_r_ = std::make_unique<runtime::dds::Reader<msg::Attitude, msg::AttitudePubSubType>>(
        *p_, runtime::dds::topic_name(ns_, "auv1", "attitude"),
        [this](const msg::Attitude& m) { att_.push(m); });
    depth_r_ = std::make_unique<runtime::dds::Reader<msg::Depth, msg::DepthPubSubType>>(
        *p_, runtime::dds::topic_name(ns_, "auv1", "depth"), [this](const msg::Depth& m) { depth_.push(m); });
  }
  std::size_t wait_dvl(std::size_t n, std::chrono::milliseconds t) {
    dvl_.wait([&](const auto& v) { return v.size() >= n; }, t);
    return dvl_.all().size();
  }

  std::string ns_;
  std::unique_ptr<runtime::dds::Participant> p_;
  std::unique_ptr<HealthWatch> health_;
  Inbox<msg::DvlVelocity> dvl_;
  Inbox<msg::Attitude> att_;
  Inbox<msg::Depth> depth_;
  std::unique_ptr<runtime::dds::Reader<msg::DvlVelocity, msg::DvlVelocityPubSubType>> dvl_r_;
  std::unique_ptr<runtime::dds::Reader<msg::Attitude, msg::AttitudePubSubType>> att_r_;
  std::unique_ptr<runtime::dds::Reader<msg::Depth, msg::DepthPubSubType>> depth_r_;
};

}  // namespace sbnav::iotest
