// The PD6 parser on fixtures written from Teledyne's format description (data/pd6/README.md)
// and on bad input.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include "sbnav/drivers/pd6/pd6.hpp"

namespace sbnav::drivers::pd6 {
namespace {

const std::string kDir = SBNAV_DRIVERS_DATA "/pd6/";
constexpr double kDeg = 3.14159265358979323846 / 180.0;

std::string read_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) ADD_FAILURE() << "cannot read " << path;
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

std::vector<Sentence> parse(Decoder& d, std::string_view bytes, std::size_t chunk) {
  std::vector<Sentence> out;
  for (std::size_t i = 0; i < bytes.size(); i += chunk) {
    d.feed(bytes.substr(i, chunk), [&](const Sentence& s) { out.push_back(s); });
  }
  d.flush();
  return out;
}

std::vector<Sentence> parse(std::string_view bytes, std::size_t chunk = 1 << 20) {
  Decoder d;
  return parse(d, bytes, chunk);
}

TEST(Pd6, fixture_ensembles_parse_into_si_units) {
  Decoder d;
  const auto s = parse(d, read_file(kDir + "ensembles.pd6"), 1 << 20);
  ASSERT_EQ(s.size(), 30u);
  EXPECT_EQ(d.counters().sentences, 30u);

  EXPECT_EQ(s[0].id, SentenceId::kSA);
  EXPECT_DOUBLE_EQ(s[0].attitude.pitch_rad, -2.31 * kDeg);
  EXPECT_DOUBLE_EQ(s[0].attitude.roll_rad, 1.05 * kDeg);
  EXPECT_DOUBLE_EQ(s[0].attitude.heading_rad, 123.45 * kDeg);

  const TimingData& t = s[1].timing;
  EXPECT_EQ(s[1].id, SentenceId::kTS);
  EXPECT_EQ(t.time_ns, 1715949045120000000);  // 2024-05-17 12:30:45.12 UTC
  EXPECT_DOUBLE_EQ(t.salinity_ppt, 35.0);
  EXPECT_DOUBLE_EQ(t.temperature_c, 12.5);
  EXPECT_DOUBLE_EQ(t.depth_m, 45.3);
  EXPECT_DOUBLE_EQ(t.sound_speed_mps, 1498.2);
  EXPECT_EQ(t.bit_errors, 0);

  EXPECT_EQ(s[2].id, SentenceId::kWI);  // water track parsed too
  EXPECT_DOUBLE_EQ(s[2].velocity.v1_mps, 0.123);

  const VelocityData& bi = s[6].velocity;
  EXPECT_EQ(s[6].id, SentenceId::kBI);
  EXPECT_TRUE(bi.valid);
  EXPECT_DOUBLE_EQ(bi.v1_mps, 0.812);
  EXPECT_DOUBLE_EQ(bi.v2_mps, -0.035);
  EXPECT_DOUBLE_EQ(bi.v3_mps, -0.003);
  EXPECT_DOUBLE_EQ(bi.error_mps, 0.001);

  EXPECT_EQ(s[7].id, SentenceId::kBS);
  const BodyVelocity b = body_velocity(s[7].velocity);
  EXPECT_TRUE(b.valid);
  EXPECT_DOUBLE_EQ(b.vx_mps, 0.812);   // longitudinal, forward
  EXPECT_DOUBLE_EQ(b.vy_mps, -0.035);  // transverse, starboard
  EXPECT_DOUBLE_EQ(b.vz_mps, 0.003);   // normal was "towards the bottom": down

  const DistanceData& bd = s[9].distance;
  EXPECT_EQ(s[9].id, SentenceId::kBD);
  EXPECT_DOUBLE_EQ(bd.east_m, 120.50);
  EXPECT_DOUBLE_EQ(bd.north_m, -88.12);
  EXPECT_DOUBLE_EQ(bd.up_m, -0.40);
  EXPECT_DOUBLE_EQ(bd.range_m, 23.45);
  EXPECT_DOUBLE_EQ(bd.time_since_good_s, 0.0);
}

TEST(Pd6, invalid_and_void_velocities_produce_no_measurement) {
  Decoder d;
  const auto s = parse(d, read_file(kDir + "ensembles.pd6"), 1 << 20);
  ASSERT_EQ(s.size(), 30u);
  for (const int i : {16, 17, 18}) {  // ensemble 2: BI, BS, BE with -32768 and V
    const VelocityData& v = s[i].velocity;
    EXPECT_FALSE(v.valid) << i;
    EXPECT_FALSE(v.status_good) << i;
    EXPECT_TRUE(std::isnan(v.v1_mps) && std::isnan(v.v2_mps) && std::isnan(v.v3_mps)) << i;
    EXPECT_FALSE(body_velocity(v).valid);
    EXPECT_TRUE(std::isnan(body_velocity(v).vx_mps));
  }
  EXPECT_DOUBLE_EQ(s[19].distance.time_since_good_s, 1.0);
  // Ensemble 3: three-beam solution, no error velocity, the rest valid; heading 360 is 0.
  EXPECT_TRUE(s[26].velocity.valid);
  EXPECT_TRUE(std::isnan(s[26].velocity.error_mps));
  EXPECT_DOUBLE_EQ(s[26].velocity.v1_mps, 0.799);
  EXPECT_DOUBLE_EQ(s[20].attitude.heading_rad, 0.0);
  EXPECT_EQ(d.counters().invalid_values, 4u);
  EXPECT_EQ(d.counters().status_void, 3u);
}

TEST(Pd6, ensembles_group_sa_to_bd) {
  const auto s = parse(read_file(kDir + "ensembles.pd6"));
  EnsembleBuilder eb;
  std::vector<Ensemble> out;
  for (const auto& x : s) {
    if (auto e = eb.add(x)) out.push_back(*e);
  }
  EXPECT_FALSE(eb.flush().has_value());
  ASSERT_EQ(out.size(), 3u);
  for (const auto& e : out) {
    EXPECT_TRUE(e.complete);
    EXPECT_TRUE(e.attitude && e.timing && e.bottom_ship && e.bottom_distance && e.water_earth);
  }
  EXPECT_TRUE(out[0].bottom_ship->valid);
  EXPECT_FALSE(out[1].bottom_ship->valid);
  EXPECT_DOUBLE_EQ(out[0].bottom_distance->range_m, 23.45);
  EXPECT_DOUBLE_EQ(out[2].timing->depth_m, 45.6);

  // An ensemble cut short by the next :SA comes out incomplete.
  EnsembleBuilder cut;
  EXPECT_FALSE(cut.add(s[0]).has_value());
  EXPECT_FALSE(cut.add(s[1]).has_value());
  const auto partial = cut.add(s[10]);
  ASSERT_TRUE(partial.has_value());
  EXPECT_FALSE(partial->complete);
  EXPECT_TRUE(partial->timing.has_value());
  EXPECT_FALSE(partial->bottom_ship.has_value());
  const auto rest = cut.flush();
  ASSERT_TRUE(rest.has_value());
  EXPECT_TRUE(rest->attitude.has_value());
}

TEST(Pd6, any_split_of_the_input_gives_the_same_sentences) {
  const std::string bytes = read_file(kDir + "ensembles.pd6") + read_file(kDir + "bad_lines.pd6");
  const auto whole = parse(bytes);
  for (const std::size_t chunk :
       {std::size_t{1}, std::size_t{2}, std::size_t{7}, std::size_t{64}}) {
    const auto split = parse(bytes, chunk);
    ASSERT_EQ(split.size(), whole.size()) << chunk;
    for (std::size_t i = 0; i < whole.size(); ++i) {
      EXPECT_EQ(split[i].id, whole[i].id);
      EXPECT_EQ(split[i].timing.time_ns, whole[i].timing.time_ns);
    }
  }
}

TEST(Pd6, each_bad_line_is_rejected_for_its_own_reason) {
  Decoder d;
  const auto s = parse(d, read_file(kDir + "bad_lines.pd6"), 5);
  ASSERT_EQ(s.size(), 2u);
  EXPECT_EQ(s[0].id, SentenceId::kTS);  // after the :SA it was run into
  EXPECT_EQ(s[1].id, SentenceId::kBE);
  EXPECT_DOUBLE_EQ(s[1].velocity.v1_mps, 0.651);
  const Counters& c = d.counters();
  EXPECT_EQ(c.run_together, 1u);
  EXPECT_EQ(c.bad_field_count, 1u);
  EXPECT_EQ(c.bad_status, 1u);
  EXPECT_EQ(c.bad_number, 1u);
  EXPECT_EQ(c.out_of_range, 2u);
  EXPECT_EQ(c.bad_bytes, 1u);
  EXPECT_EQ(c.unknown_sentence, 1u);
  EXPECT_EQ(c.garbage, 1u);
  EXPECT_EQ(c.line_too_long, 1u);
  EXPECT_EQ(c.sentences, 2u);
}

TEST(Pd6, line_ends_may_be_cr_lf_or_crlf_and_a_last_unterminated_line_is_not_trusted) {
  const auto s = parse(":BS, -1, +2, -3,A\r:BS, -4, +5, -6,A\n:BS, -7, +8, -9,A\r\n:BS, -1, +2");
  ASSERT_EQ(s.size(), 3u);
  EXPECT_DOUBLE_EQ(s[2].velocity.v2_mps, 0.008);
  Decoder d;
  parse(d, ":BS,   -35,  +812,    -3,A", 1);  // no line end: it could be cut
  EXPECT_EQ(d.counters().sentences, 0u);
  EXPECT_EQ(d.counters().run_together, 1u);
}

TEST(Pd6, parse_sentence_checks_every_field) {
  Counters c;
  Sentence s;
  EXPECT_TRUE(parse_sentence(":TS,99123123595999,40.0,-2.0,6000.0,1450.0,12A", s, c));
  EXPECT_EQ(s.timing.bit_errors, 1);
  EXPECT_EQ(s.timing.bit_code, 0x2A);
  EXPECT_EQ(s.timing.time_ns, 4102444799990000000);  // 2099-12-31 23:59:59.99
  EXPECT_FALSE(parse_sentence(":TS,23022912000000,35.0,+10.0,10.0,1500.0,0", s, c));  // 29 Feb 2023
  EXPECT_TRUE(parse_sentence(":TS,24022912000000,35.0,+10.0,10.0,1500.0,0", s, c));   // 2024: leap
  EXPECT_FALSE(parse_sentence(":TS,24022912000000,35.0,+10.0,10.0,900.0,0", s, c));   // sound speed
  EXPECT_FALSE(parse_sentence(":SA,-91.00,0.00,10.00", s, c));
  EXPECT_FALSE(parse_sentence(":SA,1.0,2.0,3.0,4.0", s, c));
  EXPECT_FALSE(parse_sentence(":SA", s, c));
  EXPECT_FALSE(parse_sentence(":SA,nan,1.0,2.0", s, c));
  EXPECT_FALSE(parse_sentence(":BS,1e3,1,1,A", s, c));
  EXPECT_FALSE(parse_sentence(":BS,40000,1,1,A", s, c));
  EXPECT_FALSE(parse_sentence(":BD,1,2,3,-4,0", s, c));  // negative range
  EXPECT_TRUE(parse_sentence(":BD,1,2,3,-32768,0", s, c));
  EXPECT_TRUE(std::isnan(s.distance.range_m));
  EXPECT_EQ(c.out_of_range, 5u);
  EXPECT_EQ(c.bad_field_count, 2u);
  EXPECT_EQ(c.bad_number, 2u);
}

}  // namespace
}  // namespace sbnav::drivers::pd6
