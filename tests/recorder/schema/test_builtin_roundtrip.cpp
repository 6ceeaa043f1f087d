// Every sbnav message type: what fastddsgen's generated code serialises, decoded from the
// embedded IDL text alone, must give back every field; the encoder must give back the bytes.
#include <fastcdr/Cdr.h>
#include <fastcdr/FastBuffer.h>
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iterator>
#include <limits>
#include <map>
#include <set>

#include "sbnav/msg/AcousticRangePubSubTypes.h"
#include "sbnav/msg/AttitudePubSubTypes.h"
#include "sbnav/msg/BeaconTargetPubSubTypes.h"
#include "sbnav/msg/DepthPubSubTypes.h"
#include "sbnav/msg/DvlVelocityPubSubTypes.h"
#include "sbnav/msg/GnssFixPubSubTypes.h"
#include "sbnav/msg/GroundTruthPubSubTypes.h"
#include "sbnav/msg/HealthPubSubTypes.h"
#include "sbnav/msg/NavEstimatePubSubTypes.h"
#include "sbnav/msg/ParticleCloudPubSubTypes.h"
#include "sbnav/msg/SoundSpeedProfilePubSubTypes.h"
#include "sbnav/recorder/schema/builtin.hpp"
#include "sbnav/recorder/schema/cdr.hpp"

namespace sch = sbnav::recorder::schema;
namespace msg = sbnav::msg;
using json = nlohmann::json;

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();

// The decoder's JSON mapping of a double, written out independently.
json d(double v) {
  if (std::isnan(v)) return "NaN";
  if (std::isinf(v)) return v > 0 ? "Infinity" : "-Infinity";
  return v;
}

struct Sample {
  std::string dds_type_name;
  std::vector<uint8_t> little;  // PubSubType::serialize (what a DataWriter sends)
  std::vector<uint8_t> big;     // the same value through Fast CDR, big-endian
  json expected;
};

template <class PubSub, class Msg>
Sample sample(Msg& m, json expected) {
  PubSub type;
  eprosima::fastrtps::rtps::SerializedPayload_t payload(type.getSerializedSizeProvider(&m)());
  EXPECT_TRUE(type.serialize(&m, &payload));
  Sample s;
  s.dds_type_name = type.getName();
  s.little.assign(payload.data, payload.data + payload.length);
  std::vector<char> buffer(payload.max_size + 16, '\0');
  eprosima::fastcdr::FastBuffer fast_buffer(buffer.data(), buffer.size());
  eprosima::fastcdr::Cdr cdr(fast_buffer, eprosima::fastcdr::Cdr::BIG_ENDIANNESS,
                             eprosima::fastcdr::Cdr::DDS_CDR);
  cdr.serialize_encapsulation();
  m.serialize(cdr);
  s.big.assign(buffer.begin(), buffer.begin() + static_cast<long>(cdr.getSerializedDataLength()));
  s.expected = std::move(expected);
  return s;
}

Sample acoustic_range() {
  msg::AcousticRange m;
  m.stamp_ns(1'234'567'890'123'456'789);
  m.transmit_ns(std::numeric_limits<int64_t>::min());
  m.next_ping_ns(std::numeric_limits<int64_t>::max());
  m.beacon_id(-7);
  m.status(255);
  m.beacon_x_m(-1234.5678);
  m.beacon_y_m(4.9e-320);  // subnormal
  m.beacon_z_m(-0.0);
  m.beacon_sigma_m(kNaN);
  m.travel_time_s(kInf);
  m.two_way(true);
  m.sound_speed_mps(1500.25);
  m.range_m(std::numeric_limits<double>::max());
  return sample<msg::AcousticRangePubSubType>(m, {{"stamp_ns", m.stamp_ns()},
                                                  {"transmit_ns", m.transmit_ns()},
                                                  {"next_ping_ns", m.next_ping_ns()},
                                                  {"beacon_id", m.beacon_id()},
                                                  {"status", m.status()},
                                                  {"beacon_x_m", d(m.beacon_x_m())},
                                                  {"beacon_y_m", d(m.beacon_y_m())},
                                                  {"beacon_z_m", d(m.beacon_z_m())},
                                                  {"beacon_sigma_m", d(m.beacon_sigma_m())},
                                                  {"travel_time_s", d(m.travel_time_s())},
                                                  {"two_way", m.two_way()},
                                                  {"sound_speed_mps", d(m.sound_speed_mps())},
                                                  {"range_m", d(m.range_m())}});
}

Sample attitude() {
  msg::Attitude m;
  m.stamp_ns(-1);
  m.heading_rad(3.141592653589793);
  m.pitch_rad(-kInf);
  m.roll_rad(-1e-300);
  return sample<msg::AttitudePubSubType>(m, {{"stamp_ns", m.stamp_ns()},
                                             {"heading_rad", d(m.heading_rad())},
                                             {"pitch_rad", d(m.pitch_rad())},
                                             {"roll_rad", d(m.roll_rad())}});
}

Sample beacon_target() {
  msg::BeaconTarget m;
  m.stamp_ns(21'600'000'000'000);
  m.x_m(-500.125);
  m.y_m(12345.0625);
  m.arrive_by_ns(21'630'000'000'001);
  return sample<msg::BeaconTargetPubSubType>(m, {{"stamp_ns", m.stamp_ns()},
                                                 {"x_m", d(m.x_m())},
                                                 {"y_m", d(m.y_m())},
                                                 {"arrive_by_ns", m.arrive_by_ns()}});
}

Sample depth() {
  msg::Depth m;
  m.stamp_ns(std::numeric_limits<int64_t>::max() - 1);
  m.depth_m(10994.0);
  return sample<msg::DepthPubSubType>(m, {{"stamp_ns", m.stamp_ns()}, {"depth_m", d(m.depth_m())}});
}

Sample dvl_velocity() {
  msg::DvlVelocity m;
  m.stamp_ns(42);
  m.vx_mps(1.0000000000000002);
  m.vy_mps(-0.3);
  m.vz_mps(kNaN);
  m.valid(false);
  m.bottom_range_m(-1.0);
  m.water_track(true);
  return sample<msg::DvlVelocityPubSubType>(m, {{"stamp_ns", m.stamp_ns()},
                                                {"vx_mps", d(m.vx_mps())},
                                                {"vy_mps", d(m.vy_mps())},
                                                {"vz_mps", d(m.vz_mps())},
                                                {"valid", m.valid()},
                                                {"bottom_range_m", d(m.bottom_range_m())},
                                                {"water_track", m.water_track()}});
}

Sample gnss_fix() {
  msg::GnssFix m;
  m.stamp_ns(1'700'000'000'000'000'000);
  m.lat_deg(43.0834);
  m.lon_deg(-131.9547);
  m.alt_m(2.5);
  m.x_m(-3.75);
  m.y_m(1e9);
  m.fix_type(6);
  m.hdop(0.7);
  m.sigma_h_m(0.015);
  return sample<msg::GnssFixPubSubType>(m, {{"stamp_ns", m.stamp_ns()},
                                            {"lat_deg", d(m.lat_deg())},
                                            {"lon_deg", d(m.lon_deg())},
                                            {"alt_m", d(m.alt_m())},
                                            {"x_m", d(m.x_m())},
                                            {"y_m", d(m.y_m())},
                                            {"fix_type", m.fix_type()},
                                            {"hdop", d(m.hdop())},
                                            {"sigma_h_m", d(m.sigma_h_m())}});
}

Sample ground_truth() {
  msg::GroundTruth m;
  m.stamp_ns(3);
  m.x_m(21600.5);
  m.y_m(-0.001);
  m.depth_m(500.0);
  m.heading_rad(-3.0);
  m.speed_mps(1.03125);
  m.speed_bias_mps(0.01);
  m.speed_scale(0.002);
  m.heading_bias_rad(kNaN);  // a beacon's: not known
  m.current_n_mps(-0.25);
  m.current_e_mps(0.0);
  m.range_scale(0.99);
  return sample<msg::GroundTruthPubSubType>(m, {{"stamp_ns", m.stamp_ns()},
                                                {"x_m", d(m.x_m())},
                                                {"y_m", d(m.y_m())},
                                                {"depth_m", d(m.depth_m())},
                                                {"heading_rad", d(m.heading_rad())},
                                                {"speed_mps", d(m.speed_mps())},
                                                {"speed_bias_mps", d(m.speed_bias_mps())},
                                                {"speed_scale", d(m.speed_scale())},
                                                {"heading_bias_rad", d(m.heading_bias_rad())},
                                                {"current_n_mps", d(m.current_n_mps())},
                                                {"current_e_mps", d(m.current_e_mps())},
                                                {"range_scale", d(m.range_scale())}});
}

Sample counter() {
  msg::Counter m;
  m.name("rejected \"nis > 25\"\\gate");
  m.value(std::numeric_limits<uint64_t>::max());
  return sample<msg::CounterPubSubType>(
      m, {{"name", "rejected \"nis > 25\"\\gate"}, {"value", m.value()}});
}

Sample health() {
  msg::Health m;
  m.stamp_ns(-86'400'000'000'000);
  const std::string name64(64, 'n');  // exactly the bound
  m.component_name(name64);
  m.state(3);
  std::vector<msg::Counter> counters(3);
  counters[0].name("");
  counters[0].value(0);
  counters[1].name("ranges late");
  counters[1].value(1ull << 40);
  counters[2].name("\xCE\xA9 \xE6\xB0\xB4 \xF0\x9F\x8C\x8A");  // UTF-8 passes as is
  counters[2].value(17);
  m.counters(counters);
  m.last_error("line1\nline2\ttab");
  json cs = json::array();
  for (const auto& c : counters)
    cs.push_back({{"name", c.name().to_string()}, {"value", c.value()}});
  return sample<msg::HealthPubSubType>(m, {{"stamp_ns", m.stamp_ns()},
                                           {"component_name", name64},
                                           {"state", m.state()},
                                           {"counters", cs},
                                           {"last_error", "line1\nline2\ttab"}});
}

Sample nav_estimate() {
  msg::NavEstimate m;
  m.stamp_ns(7'200'000'000'000);
  m.estimator("ekf");
  m.x_m(1.5e3);
  m.y_m(-2.25e3);
  m.lat_deg(kNaN);  // no datum
  m.lon_deg(-kInf);
  m.depth_m(499.875);
  m.cov_xx_m2(2.0);
  m.cov_xy_m2(-0.5);
  m.cov_yy_m2(3.0);
  m.n_eff(0.0);
  m.initialised(true);
  m.ranges_accepted(std::numeric_limits<uint32_t>::max());
  m.ranges_rejected(11);
  m.last_range_stamp_ns(7'199'950'000'000);
  m.last_range_accepted(false);
  m.last_range_reason("gate");
  m.last_range_innovation_m(212.625);
  m.last_range_nis(1808.5);
  std::vector<msg::ExtraState> xs(2);
  xs[0].name("speed_bias_mps");
  xs[0].value(0.0125);
  xs[0].sigma(3.0517578125e-05);
  xs[1].name(std::string(32, 'r'));  // exactly the bound
  xs[1].value(kNaN);
  xs[1].sigma(kInf);
  m.extra(xs);
  return sample<msg::NavEstimatePubSubType>(m, {{"stamp_ns", m.stamp_ns()},
                                                {"estimator", "ekf"},
                                                {"x_m", d(m.x_m())},
                                                {"y_m", d(m.y_m())},
                                                {"lat_deg", d(m.lat_deg())},
                                                {"lon_deg", d(m.lon_deg())},
                                                {"depth_m", d(m.depth_m())},
                                                {"cov_xx_m2", d(m.cov_xx_m2())},
                                                {"cov_xy_m2", d(m.cov_xy_m2())},
                                                {"cov_yy_m2", d(m.cov_yy_m2())},
                                                {"n_eff", d(m.n_eff())},
                                                {"initialised", m.initialised()},
                                                {"ranges_accepted", m.ranges_accepted()},
                                                {"ranges_rejected", m.ranges_rejected()},
                                                {"last_range_stamp_ns", m.last_range_stamp_ns()},
                                                {"last_range_accepted", m.last_range_accepted()},
                                                {"last_range_reason", "gate"},
                                                {"last_range_innovation_m", d(212.625)},
                                                {"last_range_nis", d(1808.5)},
                                                {"extra", json::array({{{"name", "speed_bias_mps"},
                                                                        {"value", d(0.0125)},
                                                                        {"sigma", d(3.0517578125e-05)}},
                                                                       {{"name", std::string(32, 'r')},
                                                                        {"value", d(kNaN)},
                                                                        {"sigma", d(kInf)}}})}});
}

Sample extra_state() {
  msg::ExtraState m;
  m.name("heading_bias_rad");
  m.value(-0.00174532925199433);
  m.sigma(8.7e-05);
  return sample<msg::ExtraStatePubSubType>(
      m, {{"name", "heading_bias_rad"}, {"value", d(m.value())}, {"sigma", d(m.sigma())}});
}

Sample particle_cloud() {
  msg::ParticleCloud m;
  m.stamp_ns(5);
  m.estimator(std::string(32, 'p'));
  m.x_m({1.5f, -2.25f, std::numeric_limits<float>::max(), std::numeric_limits<float>::denorm_min(),
         std::numeric_limits<float>::quiet_NaN(), 0.1f});
  m.y_m({});
  m.weight({0.125f, -std::numeric_limits<float>::infinity()});
  json xs = json::array();
  for (float f : m.x_m()) xs.push_back(d(static_cast<double>(f)));
  json ws = json::array();
  for (float f : m.weight()) ws.push_back(d(static_cast<double>(f)));
  return sample<msg::ParticleCloudPubSubType>(m, {{"stamp_ns", m.stamp_ns()},
                                                  {"estimator", std::string(32, 'p')},
                                                  {"x_m", xs},
                                                  {"y_m", json::array()},
                                                  {"weight", ws}});
}

Sample sound_speed_profile() {
  msg::SoundSpeedProfile m;
  m.stamp_ns(-7);
  m.source("ctd");
  m.depth_m({0.0, 12.5, 500.0});
  m.c_mps({1520.25, kNaN, 1482.0});
  return sample<msg::SoundSpeedProfilePubSubType>(m, {{"stamp_ns", m.stamp_ns()},
                                                      {"source", "ctd"},
                                                      {"depth_m", {d(0.0), d(12.5), d(500.0)}},
                                                      {"c_mps", {d(1520.25), d(kNaN), d(1482.0)}}});
}

// One entry per type in builtin_idl(); a new IDL file needs one here.
const std::map<std::string, std::function<Sample()>>& cases() {
  static const std::map<std::string, std::function<Sample()>> table = {
      {"sbnav::msg::AcousticRange", acoustic_range},
      {"sbnav::msg::Attitude", attitude},
      {"sbnav::msg::BeaconTarget", beacon_target},
      {"sbnav::msg::Counter", counter},
      {"sbnav::msg::Depth", depth},
      {"sbnav::msg::DvlVelocity", dvl_velocity},
      {"sbnav::msg::ExtraState", extra_state},
      {"sbnav::msg::GnssFix", gnss_fix},
      {"sbnav::msg::GroundTruth", ground_truth},
      {"sbnav::msg::Health", health},
      {"sbnav::msg::NavEstimate", nav_estimate},
      {"sbnav::msg::ParticleCloud", particle_cloud},
      {"sbnav::msg::SoundSpeedProfile", sound_speed_profile}};
  return table;
}

void scalar_leaves(const json& j, std::vector<std::string>& out) {
  if (j.is_structured()) {
    for (const auto& v : j) scalar_leaves(v, out);
  } else if (!j.is_boolean() &&
             !(j.is_string() && (j == "NaN" || j == "Infinity" || j == "-Infinity" || j == ""))) {
    out.push_back(j.dump());
  }
}

std::vector<std::string> builtin_names() {
  std::vector<std::string> names;
  for (const auto& [name, idl] : sch::builtin_idl()) names.push_back(name);
  return names;
}

std::string test_name(const testing::TestParamInfo<std::string>& info) {
  return info.param.substr(info.param.rfind(':') + 1);
}

class BuiltinRoundTrip : public testing::TestWithParam<std::string> {
 protected:
  void SetUp() override {
    const auto it = cases().find(GetParam());
    if (it == cases().end()) {
      FAIL() << "type " << GetParam() << " has no round-trip test: add one to cases() in "
             << __FILE__;
    }
    sample_ = it->second();
  }
  sch::TypeRegistry registry() const {
    return sch::TypeRegistry::from_idl(sch::builtin_idl().at(GetParam()));
  }
  Sample sample_;
};

}  // namespace

TEST(BuiltinIdl, maps_every_struct_of_every_idl_file_to_that_files_text) {
  const std::filesystem::path dir = std::filesystem::path(SBNAV_SOURCE_DIR) / "idl/sbnav/msg";
  std::size_t structs = 0;
  for (const auto& entry : std::filesystem::directory_iterator(dir)) {
    if (entry.path().extension() != ".idl") continue;
    std::ifstream in(entry.path());
    const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    const auto names = sch::TypeRegistry::from_idl(text).message_type_names();
    ASSERT_FALSE(names.empty()) << entry.path();
    for (const auto& name : names) {
      ASSERT_EQ(sch::builtin_idl().count(name), 1u) << name << " of " << entry.path();
      EXPECT_EQ(sch::builtin_idl().at(name), text) << name;
      ++structs;
    }
  }
  EXPECT_EQ(sch::builtin_idl().size(), structs);
  EXPECT_GE(structs, 11u);
}

TEST(BuiltinIdl, finds_texts_by_the_dds_type_names_fastddsgen_registers) {
  for (const auto& [name, make] : cases()) {
    const Sample s = make();
    const std::string* idl = sch::find_builtin_idl(s.dds_type_name);
    ASSERT_NE(idl, nullptr) << s.dds_type_name;
    EXPECT_EQ(idl, &sch::builtin_idl().at(name));
  }
  const std::string* nav = &sch::builtin_idl().at("sbnav::msg::NavEstimate");
  EXPECT_EQ(sch::find_builtin_idl("::sbnav::msg::NavEstimate"), nav);
  EXPECT_EQ(sch::find_builtin_idl("sbnav/msg/NavEstimate"), nav);
  EXPECT_EQ(sch::find_builtin_idl("sbnav::msg::dds_::NavEstimate_"), nav);
  EXPECT_EQ(sch::find_builtin_idl("sbnav::msg::Nope"), nullptr);
  EXPECT_EQ(sch::find_builtin_idl("NavEstimate"), nullptr);
  EXPECT_EQ(sch::find_builtin_idl(""), nullptr);
}

TEST_P(BuiltinRoundTrip, decodes_every_field_fastddsgen_serialised) {
  const auto r = registry();
  std::vector<std::string> leaves;
  scalar_leaves(sample_.expected, leaves);
  EXPECT_EQ(std::set<std::string>(leaves.begin(), leaves.end()).size(), leaves.size())
      << "test values must be distinct: " << sample_.expected.dump();
  ASSERT_EQ(sample_.little[1], 0x01);  // CDR_LE, what Fast DDS writes on x86
  const json little = sch::decode_cdr(r, GetParam(), sample_.little.data(), sample_.little.size());
  EXPECT_EQ(little, sample_.expected) << little.dump();
  ASSERT_EQ(sample_.big[1], 0x00);
  ASSERT_NE(sample_.big, sample_.little);
  const json big = sch::decode_cdr(r, GetParam(), sample_.big.data(), sample_.big.size());
  EXPECT_EQ(big, sample_.expected) << big.dump();
  EXPECT_NO_THROW((void)little.dump());
}

TEST_P(BuiltinRoundTrip, keeps_the_idl_member_order_in_ordered_output) {
  const auto r = registry();
  const auto ordered =
      sch::decode_cdr_ordered(r, GetParam(), sample_.little.data(), sample_.little.size());
  std::vector<std::string> keys;
  for (auto it = ordered.begin(); it != ordered.end(); ++it) keys.push_back(it.key());
  std::vector<std::string> members;
  for (const auto& m : r.find_struct(GetParam())->members) members.push_back(m.name);
  EXPECT_EQ(keys, members);
  EXPECT_EQ(json(ordered), sample_.expected);
}

TEST_P(BuiltinRoundTrip, encodes_the_bytes_fastddsgen_serialised) {
  const auto r = registry();
  EXPECT_EQ(sch::encode_cdr(r, GetParam(), sample_.expected, sch::Endianness::little),
            sample_.little);
  EXPECT_EQ(sch::encode_cdr(r, GetParam(), sample_.expected, sch::Endianness::big), sample_.big);
}

TEST_P(BuiltinRoundTrip, refuses_every_truncation_with_a_cdr_error) {
  const auto r = registry();
  for (const auto* bytes : {&sample_.little, &sample_.big}) {
    for (std::size_t n = 0; n < bytes->size(); ++n) {
      const std::vector<uint8_t> cut(bytes->begin(), bytes->begin() + static_cast<long>(n));
      EXPECT_THROW(sch::decode_cdr(r, GetParam(), cut.data(), cut.size()), sch::CdrError)
          << n << " of " << bytes->size() << " bytes";
    }
  }
}

INSTANTIATE_TEST_SUITE_P(EveryType, BuiltinRoundTrip, testing::ValuesIn(builtin_names()),
                         test_name);

TEST(BuiltinRoundTrip, nan_latitude_reads_back_through_as_double) {
  const Sample s = nav_estimate();
  const sch::MessageDecoder decoder(*sch::find_builtin_idl(s.dds_type_name), s.dds_type_name);
  const json j = decoder.decode(s.little.data(), s.little.size());
  EXPECT_TRUE(std::isnan(sch::as_double(j["lat_deg"])));
  EXPECT_EQ(sch::as_double(j["lon_deg"]), -kInf);
  EXPECT_EQ(sch::as_double(j["x_m"]), 1.5e3);
  EXPECT_EQ(sch::as_double(j["ranges_rejected"]), 11.0);
  EXPECT_THROW(sch::as_double(j["estimator"]), sch::SchemaError);
  const Sample a = acoustic_range();
  const json r =
      sch::decode_cdr(sch::TypeRegistry::from_idl(*sch::find_builtin_idl(a.dds_type_name)),
                      a.dds_type_name, a.little.data(), a.little.size());
  EXPECT_TRUE(std::signbit(sch::as_double(r["beacon_z_m"])));  // -0.0 stays negative
}

TEST(BuiltinRoundTrip, health_with_more_counters_than_the_bound_is_refused) {
  // fastddsgen 2.x does not check sequence bounds when serialising: sbnav's writers must.
  msg::Health m;
  m.component_name("estimator");
  m.counters(std::vector<msg::Counter>(65));
  const Sample s = sample<msg::HealthPubSubType>(m, {});
  const auto r = sch::TypeRegistry::from_idl(*sch::find_builtin_idl("sbnav::msg::Health"));
  try {
    sch::decode_cdr(r, "sbnav::msg::Health", s.little.data(), s.little.size());
    FAIL() << "decoded 65 counters of sequence<Counter, 64>";
  } catch (const sch::CdrError& e) {
    EXPECT_EQ(e.field_path(), "counters");
    EXPECT_EQ(e.offset(),
              4u + 8 + 4 + 10 + 1 + 1);  // stamp, name length + "estimator\0", state, pad
    EXPECT_NE(std::string(e.what()).find("sequence of 65 elements exceeds its bound 64"),
              std::string::npos)
        << e.what();
  }
}

// The seed corpus of the cdr_decode fuzz target: one serialised sample of every type, the
// first byte the type's index in builtin_idl(). SBNAV_WRITE_FUZZ_SEEDS=1 rewrites it.
TEST(FuzzSeeds, cdr_decode_corpus_holds_a_sample_of_every_type) {
  const std::filesystem::path dir =
      std::filesystem::path(SBNAV_SOURCE_DIR) / "recorder/schema/fuzz/corpus/cdr_decode";
  const auto names = builtin_names();
  const bool write = std::getenv("SBNAV_WRITE_FUZZ_SEEDS") != nullptr;
  for (std::size_t i = 0; i < names.size(); ++i) {
    SCOPED_TRACE(names[i]);
    const auto it = cases().find(names[i]);
    ASSERT_NE(it, cases().end());
    const Sample s = it->second();
    for (const auto* bytes : {&s.little, &s.big}) {
      std::vector<uint8_t> seed{static_cast<uint8_t>(i)};
      seed.insert(seed.end(), bytes->begin(), bytes->end());
      const auto path = dir / (test_name({names[i], 0}) + (bytes == &s.little ? ".le" : ".be"));
      if (write) {
        std::ofstream(path, std::ios::binary)
            .write(reinterpret_cast<const char*>(seed.data()), static_cast<long>(seed.size()));
      }
      std::ifstream in(path, std::ios::binary);
      const std::vector<uint8_t> stored((std::istreambuf_iterator<char>(in)),
                                        std::istreambuf_iterator<char>());
      EXPECT_EQ(stored, seed) << path << " is stale: run with SBNAV_WRITE_FUZZ_SEEDS=1";
    }
  }
}
