// Payloads of an older schema republished in the current one (upgrade.hpp): what `sbnav bag
// play` and `sbnav replay` do with a bag recorded before members were appended to a type.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "sbnav/msg/DvlVelocityPubSubTypes.h"
#include "support/older_schemas.hpp"
#include "sbnav/recorder/schema/builtin.hpp"
#include "sbnav/recorder/schema/cdr.hpp"
#include "sbnav/recorder/schema/upgrade.hpp"

namespace sch = sbnav::recorder::schema;
using json = nlohmann::json;

namespace {

const char* const kOldDvl = sbnav::test::kDvlVelocityBeforeWaterTrack;

const std::string& current_dvl() {
  const std::string* idl = sch::find_builtin_idl("sbnav::msg::DvlVelocity");
  EXPECT_NE(idl, nullptr);
  static const std::string text = idl ? *idl : std::string();
  return text;
}

std::vector<uint8_t> old_payload() {
  const auto reg = sch::TypeRegistry::from_idl(kOldDvl);
  return sch::encode_cdr(reg, "sbnav::msg::DvlVelocity",
                         {{"stamp_ns", 42}, {"vx_mps", 1.25}, {"vy_mps", -0.5}, {"vz_mps", "NaN"},
                          {"valid", true}, {"bottom_range_m", 31.5}});
}

bool generated_type_reads(const std::vector<uint8_t>& bytes, sbnav::msg::DvlVelocity& out) {
  sbnav::msg::DvlVelocityPubSubType type;
  eprosima::fastrtps::rtps::SerializedPayload_t payload(static_cast<uint32_t>(bytes.size()));
  std::copy(bytes.begin(), bytes.end(), payload.data);
  payload.length = static_cast<uint32_t>(bytes.size());
  return type.deserialize(&payload, &out);
}

TEST(SchemaUpgrade, fast_dds_generated_code_refuses_a_payload_recorded_before_an_append) {
  // Why the upgrade exists: without it, replaying an older bag loses every DVL sample.
  sbnav::msg::DvlVelocity m;
  EXPECT_FALSE(generated_type_reads(old_payload(), m));
}

TEST(SchemaUpgrade, an_older_dvl_velocity_is_republished_with_water_track_false_and_every_value_kept) {
  const sch::PayloadUpgrade up(kOldDvl, current_dvl(), "sbnav::msg::DvlVelocity");
  ASSERT_EQ(up.change(), sch::SchemaChange::appended);
  const auto bytes = up(old_payload().data(), old_payload().size());
  sbnav::msg::DvlVelocity m;
  ASSERT_TRUE(generated_type_reads(bytes, m));
  EXPECT_EQ(m.stamp_ns(), 42);
  EXPECT_EQ(m.vx_mps(), 1.25);
  EXPECT_EQ(m.vy_mps(), -0.5);
  EXPECT_TRUE(std::isnan(m.vz_mps()));
  EXPECT_TRUE(m.valid());
  EXPECT_EQ(m.bottom_range_m(), 31.5);
  EXPECT_FALSE(m.water_track());
}

TEST(SchemaUpgrade, the_same_type_passes_unchanged_even_when_the_text_differs) {
  const std::string commented = std::string("// a comment the bag's copy has\n") + kOldDvl;
  const sch::PayloadUpgrade up(kOldDvl, commented, "sbnav::msg::DvlVelocity");
  EXPECT_EQ(up.change(), sch::SchemaChange::same);
  const auto p = old_payload();
  EXPECT_EQ(up(p.data(), p.size()), p);
}

TEST(SchemaUpgrade, members_appended_inside_a_nested_struct_and_sequence_get_zero_values) {
  const char* older = "module m { struct In { double a; }; struct Out { In one; sequence<In> many; }; };";
  const char* newer =
      "module m { enum Mode { kOff, kOn }; struct In { double a; string name; Mode mode; long k[2]; };"
      " struct Out { In one; sequence<In> many; boolean tail; }; };";
  const sch::PayloadUpgrade up(older, newer, "m::Out");
  ASSERT_EQ(up.change(), sch::SchemaChange::appended);
  const auto old_bytes = sch::encode_cdr(sch::TypeRegistry::from_idl(older), "m::Out",
                                         {{"one", {{"a", 1.5}}}, {"many", json::array({{{"a", 2.5}}, {{"a", 3.5}}})}});
  const auto bytes = up(old_bytes.data(), old_bytes.size());
  const json v = sch::decode_cdr(sch::TypeRegistry::from_idl(newer), "m::Out", bytes.data(), bytes.size());
  EXPECT_EQ(v["one"]["a"], 1.5);
  EXPECT_EQ(v["one"]["name"], "");
  EXPECT_EQ(v["one"]["mode"], "kOff");
  EXPECT_EQ(v["one"]["k"], json::array({0, 0}));
  ASSERT_EQ(v["many"].size(), 2u);
  EXPECT_EQ(v["many"][1]["a"], 3.5);
  EXPECT_EQ(v["many"][1]["name"], "");
  EXPECT_EQ(v["tail"], false);
}

TEST(SchemaUpgrade, a_change_that_is_not_an_append_is_refused_naming_the_member) {
  const auto refused = [](const char* older, const char* newer) {
    try {
      sch::PayloadUpgrade(older, newer, "m::S");
    } catch (const sch::SchemaError& e) {
      return std::string(e.what());
    }
    return std::string("accepted");
  };
  EXPECT_NE(refused("module m { struct S { double a; double b; }; };", "module m { struct S { double a; }; };")
                .find("members were removed"),
            std::string::npos);
  EXPECT_NE(refused("module m { struct S { double a; double b; }; };", "module m { struct S { double a; double c; }; };")
                .find("member b: is now c"),
            std::string::npos);
  EXPECT_NE(refused("module m { struct S { double a; }; };", "module m { struct S { float a; }; };")
                .find("member a: was double, is float"),
            std::string::npos);
  EXPECT_NE(refused("module m { struct S { string<8> a; }; };", "module m { struct S { string<9> a; }; };")
                .find("member a: its bound changed"),
            std::string::npos);
  EXPECT_NE(refused("module m { struct S { double a; }; };", "module m { struct T { double a; }; };")
                .find("not in both schemas"),
            std::string::npos);
}

TEST(SchemaUpgrade, a_payload_the_older_schema_cannot_decode_throws_a_cdr_error) {
  const sch::PayloadUpgrade up(kOldDvl, current_dvl(), "sbnav::msg::DvlVelocity");
  const std::vector<uint8_t> cut{0x00, 0x01, 0x00, 0x00, 0x2a};
  EXPECT_THROW(up(cut.data(), cut.size()), sch::CdrError);
}

}  // namespace
