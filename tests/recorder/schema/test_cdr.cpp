// The CDR decoder and encoder on hand-written schemas: payloads from Fast CDR (an independent
// writer) and from hand-written bytes; every kind of bad input.
#include <fastcdr/Cdr.h>
#include <fastcdr/FastBuffer.h>
#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "sbnav/recorder/schema/cdr.hpp"

namespace sch = sbnav::recorder::schema;
using json = nlohmann::json;
using FastCdr = eprosima::fastcdr::Cdr;

namespace {

// A Fast CDR writer into a zeroed buffer, encapsulation header first.
class Writer {
 public:
  explicit Writer(bool big_endian = false)
      : buffer_(1 << 16, '\0'),
        fast_buffer_(buffer_.data(), buffer_.size()),
        cdr_(fast_buffer_, big_endian ? FastCdr::BIG_ENDIANNESS : FastCdr::LITTLE_ENDIANNESS,
             FastCdr::DDS_CDR) {
    cdr_.serialize_encapsulation();
  }
  FastCdr& cdr() { return cdr_; }
  std::size_t size() const { return cdr_.getSerializedDataLength(); }
  std::vector<uint8_t> bytes() const {
    return std::vector<uint8_t>(buffer_.begin(), buffer_.begin() + static_cast<long>(size()));
  }

 private:
  std::vector<char> buffer_;
  eprosima::fastcdr::FastBuffer fast_buffer_;
  FastCdr cdr_;
};

const char* const kAllIdl = R"(
module t {
  enum Mode { OFF, ON, @value(7) AUTO };
  struct Inner { string<8> tag; sequence<octet> blob; };
  struct All {
    boolean b; octet o; char c; wchar w; int8 i8; uint8 u8; short s; unsigned short us;
    long l; unsigned long ul; long long ll; unsigned long long ull; float f; double d;
    string text; Mode mode; Inner inner; sequence<Inner, 3> items; long grid[2][3];
  };
};)";

void write_inner(FastCdr& c, const std::string& tag, const std::vector<uint8_t>& blob) {
  c << tag << blob;
}

// t::All with `items_1_tag` as the tag of items[1]; `offset` gets that string's offset.
std::vector<uint8_t> all_payload(bool big, const std::string& items_1_tag = "yz",
                                 std::size_t* offset = nullptr) {
  Writer w(big);
  FastCdr& c = w.cdr();
  c << true << uint8_t{0xAB} << 'Z' << static_cast<wchar_t>(0x3A9) << int8_t{-5} << uint8_t{200}
    << int16_t{-300} << uint16_t{60000} << int32_t{-70000} << uint32_t{4000000000u}
    << int64_t{-9000000000000} << uint64_t{18000000000000000000ull} << 1.5f << -2.75
    << std::string("hello") << uint32_t{7};
  write_inner(c, "abc", {1, 2, 3});
  c << uint32_t{2};
  write_inner(c, "x", {});
  if (offset != nullptr) *offset = (w.size() + 3) / 4 * 4;
  write_inner(c, items_1_tag, {255});
  const int32_t grid[6] = {1, 2, 3, 4, 5, 6};
  c.serializeArray(grid, 6);
  return w.bytes();
}

const json kAllJson = json::parse(R"({
  "b": true, "o": 171, "c": "Z", "w": "\u03a9", "i8": -5, "u8": 200, "s": -300, "us": 60000,
  "l": -70000, "ul": 4000000000, "ll": -9000000000000, "ull": 18000000000000000000,
  "f": 1.5, "d": -2.75, "text": "hello", "mode": "AUTO",
  "inner": {"tag": "abc", "blob": [1, 2, 3]},
  "items": [{"tag": "x", "blob": []}, {"tag": "yz", "blob": [255]}],
  "grid": [[1, 2, 3], [4, 5, 6]]})");

sch::TypeRegistry all() { return sch::TypeRegistry::from_idl(kAllIdl); }

json decode(const sch::TypeRegistry& r, const std::string& type, const std::vector<uint8_t>& b,
            const sch::DecodeOptions& options = {}) {
  return sch::decode_cdr(r, type, b.data(), b.size(), options);
}

// The CdrError decoding `bytes` raises (fails the test if there is none).
sch::CdrError decode_error(const sch::TypeRegistry& r, const std::string& type,
                           const std::vector<uint8_t>& bytes,
                           const sch::DecodeOptions& options = {}) {
  try {
    const json j = decode(r, type, bytes, options);
    ADD_FAILURE() << "decoded " << j.dump();
  } catch (const sch::CdrError& e) {
    return e;
  }
  return sch::CdrError("none", 0, "");
}

bool contains(const std::exception& e, const std::string& part) {
  return std::string(e.what()).find(part) != std::string::npos;
}

std::vector<uint8_t> le(std::initializer_list<int> body) {
  std::vector<uint8_t> b{0x00, 0x01, 0x00, 0x00};
  for (int x : body) b.push_back(static_cast<uint8_t>(x));
  return b;
}

}  // namespace

TEST(CdrDecode, reads_every_kind_little_and_big_endian) {
  const auto r = all();
  EXPECT_EQ(decode(r, "t::All", all_payload(false)), kAllJson);
  EXPECT_EQ(decode(r, "t::All", all_payload(true)), kAllJson);
  EXPECT_NE(all_payload(false), all_payload(true));
}

TEST(CdrEncode, writes_the_bytes_fast_cdr_writes) {
  const auto r = all();
  EXPECT_EQ(sch::encode_cdr(r, "t::All", kAllJson), all_payload(false));
  EXPECT_EQ(sch::encode_cdr(r, "t::All", kAllJson, sch::Endianness::big), all_payload(true));
}

TEST(CdrDecode, aligns_relative_to_the_end_of_the_encapsulation_header) {
  const auto r = sch::TypeRegistry::from_idl(
      "struct A { octet a; double b; octet c; short d; long long e; boolean f; long g; };");
  const std::vector<uint8_t> bytes =
      le({0x11, 0,    0,    0,    0,    0,    0,    0,       // a, 7 bytes padding
          0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0xF0, 0x3F,    // b = 1.0 at payload offset 8
          0x22, 0,    0x02, 0x01, 0,    0,    0,    0,       // c, pad, d = 0x0102, pad to 24
          0x01, 0x02, 0x03, 0x04, 0x05, 0x06, 0x07, 0x08,    // e
          0x01, 0,    0,    0,    0xFE, 0xFF, 0xFF, 0xFF});  // f, pad, g = -2
  const json expected = {
      {"a", 0x11}, {"b", 1.0}, {"c", 0x22}, {"d", 0x0102}, {"e", 0x0807060504030201},
      {"f", true}, {"g", -2}};
  EXPECT_EQ(decode(r, "A", bytes), expected);
  EXPECT_EQ(sch::encode_cdr(r, "A", expected), bytes);
}

TEST(CdrDecode, refuses_other_encapsulations_clearly) {
  const auto r = sch::TypeRegistry::from_idl("struct S { long x; };");
  const auto pl = decode_error(r, "S", {0x00, 0x03, 0x00, 0x00, 1, 0, 0, 0});
  EXPECT_TRUE(contains(pl, "PL_CDR encapsulation")) << pl.what();
  EXPECT_EQ(pl.offset(), 0u);
  const auto x2 = decode_error(r, "S", {0x00, 0x07, 0x00, 0x00, 1, 0, 0, 0});
  EXPECT_TRUE(contains(x2, "XCDR2 encapsulation 0x0007 is not supported")) << x2.what();
  const auto odd = decode_error(r, "S", {0x12, 0x34, 0x00, 0x00, 1, 0, 0, 0});
  EXPECT_TRUE(contains(odd, "unknown encapsulation 0x1234")) << odd.what();
  const auto short_header = decode_error(r, "S", {0x00, 0x01, 0x00});
  EXPECT_TRUE(contains(short_header, "shorter than the 4-byte encapsulation header"));
  EXPECT_THROW(sch::decode_cdr(r, "S", nullptr, 0), sch::CdrError);
  EXPECT_EQ(decode(r, "S", {0x00, 0x00, 0x00, 0x00, 0, 0, 0, 5}), json({{"x", 5}}));
}

TEST(CdrDecode, checks_lengths_against_the_bytes_left_before_allocating) {
  const auto s = sch::TypeRegistry::from_idl("struct S { string s; };");
  const auto e1 = decode_error(s, "S", le({0xF0, 0xFF, 0xFF, 0xFF, 'a', 0}));
  EXPECT_TRUE(contains(e1, "S.s: string length 4294967280 exceeds the 2 bytes left (byte 4)"))
      << e1.what();
  EXPECT_EQ(e1.field_path(), "s");
  const auto q = sch::TypeRegistry::from_idl(
      "struct E { long a; long b; }; struct Q { sequence<double> v; sequence<E> e; };");
  std::vector<uint8_t> huge = le({0xFF, 0xFF, 0xFF, 0xFF});
  huge.resize(huge.size() + 16, 0);
  const auto e2 = decode_error(q, "Q", huge);
  EXPECT_TRUE(contains(e2,
                       "sequence of 4294967295 elements needs at least 34359738360 bytes, "
                       "16 left"))
      << e2.what();
  // Three 8-byte structs announced, 16 bytes present.
  const auto e3 = decode_error(
      q, "Q", le({0, 0, 0, 0, 3, 0, 0, 0, 1, 0, 0, 0, 2, 0, 0, 0, 3, 0, 0, 0, 4, 0, 0, 0}));
  EXPECT_TRUE(contains(e3, "Q.e: sequence of 3 elements needs at least 24 bytes, 16 left"))
      << e3.what();
  const auto a = sch::TypeRegistry::from_idl("struct A { double big[1000][1000]; };");
  const auto e4 = decode_error(a, "A", le({0, 0, 0, 0, 0, 0, 0, 0}));
  EXPECT_TRUE(contains(e4, "array of 1000000 elements needs at least 8000000 bytes, 8 left"))
      << e4.what();
}

TEST(CdrDecode, checks_bounds_of_strings_and_sequences) {
  const auto r =
      sch::TypeRegistry::from_idl("struct B { string<4> s; }; struct Q { sequence<long, 2> v; };");
  EXPECT_EQ(decode(r, "B", le({5, 0, 0, 0, 'a', 'b', 'c', 'd', 0})), json({{"s", "abcd"}}));
  const auto e1 = decode_error(r, "B", le({6, 0, 0, 0, 'h', 'e', 'l', 'l', 'o', 0}));
  EXPECT_TRUE(contains(e1, "string of 5 bytes exceeds its bound 4")) << e1.what();
  EXPECT_EQ(decode(r, "Q", le({2, 0, 0, 0, 1, 0, 0, 0, 2, 0, 0, 0})), json({{"v", {1, 2}}}));
  const auto e2 = decode_error(r, "Q", le({3, 0, 0, 0, 1, 0, 0, 0, 2, 0, 0, 0, 3, 0, 0, 0}));
  EXPECT_TRUE(contains(e2, "sequence of 3 elements exceeds its bound 2")) << e2.what();
}

TEST(CdrDecode, reads_strings_as_utf8_and_replaces_invalid_bytes) {
  const auto r = sch::TypeRegistry::from_idl("struct S { string s; };");
  const auto e = decode_error(r, "S", le({3, 0, 0, 0, 'a', 'b', 'c'}));
  EXPECT_TRUE(contains(e, "string is not NUL-terminated")) << e.what();
  EXPECT_EQ(decode(r, "S", le({0, 0, 0, 0})), json({{"s", ""}}));
  EXPECT_EQ(decode(r, "S", le({1, 0, 0, 0, 0})), json({{"s", ""}}));
  const json bad = decode(r, "S", le({7, 0, 0, 0, 'a', 0xFF, 0xC0, 0xAF, 0xED, 'b', 0}));
  EXPECT_EQ(bad["s"],
            "a\xEF\xBF\xBD\xEF\xBF\xBD\xEF\xBF\xBD\xEF\xBF\xBD"
            "b");
  EXPECT_NO_THROW((void)bad.dump());
  // Overlong, surrogate and beyond-U+10FFFF forms are not UTF-8 either.
  const json forms =
      decode(r, "S", le({10, 0, 0, 0, 0xE0, 0x80, 0xAF, 0xED, 0xA0, 0x80, 0xF4, 0x90, 0x80, 0}));
  EXPECT_EQ(forms["s"].get<std::string>().find_first_not_of("\xEF\xBF\xBD"), std::string::npos);
  const json kept = decode(r, "S", le({9, 0, 0, 0, 0xCE, 0xA9, 0xF0, 0x9F, 0x8C, 0x8A, 'a', 0, 0}));
  EXPECT_EQ(kept["s"], std::string("\xCE\xA9\xF0\x9F\x8C\x8A"
                                   "a\0",
                                   8));
}

TEST(CdrDecode, refuses_bad_booleans_and_unknown_enumerators) {
  const auto r = all();
  auto bytes = all_payload(false);
  bytes[4] = 2;
  const auto e1 = decode_error(r, "t::All", bytes);
  EXPECT_TRUE(contains(e1, "t::All.b: boolean byte is 2, not 0 or 1 (byte 4)")) << e1.what();
  const auto mode = sch::TypeRegistry::from_idl("enum M { A, B }; struct S { M m; };");
  EXPECT_EQ(decode(mode, "S", le({1, 0, 0, 0})), json({{"m", "B"}}));
  const auto e2 = decode_error(mode, "S", le({5, 0, 0, 0}));
  EXPECT_TRUE(contains(e2, "5 is not an enumerator of M")) << e2.what();
}

TEST(CdrDecode, allows_alignment_padding_after_the_value_and_no_more) {
  const auto r = sch::TypeRegistry::from_idl("struct S { octet x; };");
  EXPECT_EQ(decode(r, "S", le({9, 0, 0, 0, 0, 0, 0, 0})), json({{"x", 9}}));
  const auto e = decode_error(r, "S", le({9, 0, 0, 0, 0, 0, 0, 0, 0}));
  EXPECT_TRUE(contains(e, "8 bytes left after the end of the value")) << e.what();
  sch::DecodeOptions strict;
  strict.max_trailing_bytes = 0;
  EXPECT_THROW(decode(r, "S", le({9, 0}), strict), sch::CdrError);
}

TEST(CdrDecode, limits_nesting_depth) {
  const auto r = sch::TypeRegistry::from_idl("struct Node; struct Node { sequence<Node> kids; };");
  const auto nested = [](int levels) {
    std::vector<uint8_t> b{0x00, 0x01, 0x00, 0x00};
    for (int i = 0; i < levels; ++i) b.insert(b.end(), {1, 0, 0, 0});
    b.insert(b.end(), {0, 0, 0, 0});
    return b;
  };
  const json ten = decode(r, "Node", nested(10));
  EXPECT_EQ(sch::find_field(ten,
                            "kids[0].kids[0].kids[0].kids[0].kids[0].kids[0].kids[0].kids"
                            "[0].kids[0].kids[0].kids")
                ->size(),
            0u);
  const auto e = decode_error(r, "Node", nested(100000));
  EXPECT_TRUE(contains(e, "nesting deeper than 64 levels")) << e.what();
  sch::DecodeOptions shallow;
  shallow.max_depth = 4;
  EXPECT_NO_THROW(decode(r, "Node", nested(1), shallow));
  EXPECT_THROW(decode(r, "Node", nested(2), shallow), sch::CdrError);
}

TEST(CdrDecode, names_the_field_path_and_byte_offset_of_an_error) {
  const auto r = all();
  std::size_t offset = 0;
  const auto e = decode_error(r, "t::All", all_payload(false, "too long!", &offset));
  EXPECT_EQ(e.field_path(), "items[1].tag");
  EXPECT_EQ(e.offset(), offset);
  EXPECT_EQ(std::string(e.what()),
            "t::All.items[1].tag: string of 9 bytes exceeds its bound 8 "
            "(byte " +
                std::to_string(offset) + ")");
}

TEST(CdrDecode, survives_garbage_and_mutations_with_cdr_errors_only) {
  const auto r = all();
  uint64_t state = 12345;
  const auto next = [&state] {
    state = state * 6364136223846793005ull + 1442695040888963407ull;
    return static_cast<uint8_t>(state >> 56);
  };
  int decoded = 0;
  for (int n = 0; n < 20000; ++n) {
    std::vector<uint8_t> b(static_cast<std::size_t>(next()) % 160);
    for (auto& x : b) x = next();
    if (b.size() >= 2 && n % 2 == 0) b[0] = 0, b[1] = static_cast<uint8_t>(n % 4 == 0);
    try {
      (void)decode(r, "t::All", b).dump();
      ++decoded;
    } catch (const sch::CdrError&) {
    }
  }
  const auto valid = all_payload(false);
  for (std::size_t i = 0; i < valid.size(); ++i) {
    for (uint8_t v : {uint8_t{0x00}, uint8_t{0x01}, uint8_t{0x7F}, uint8_t{0x80}, uint8_t{0xFF}}) {
      auto b = valid;
      b[i] = v;
      try {
        (void)decode(r, "t::All", b).dump();
        ++decoded;
      } catch (const sch::CdrError&) {
      }
    }
  }
  EXPECT_GT(decoded, 0);  // mutations of padding and values still decode
}

TEST(CdrDecode, decodes_unions_as_discriminator_and_selected_member) {
  const auto r = sch::TypeRegistry::from_idl(R"(
    module u {
      enum K { NONE, NUM, TEXT };
      union V switch (K) { case NUM: double num; case TEXT: string text; };
      union W switch (long) { case 1: octet one; default: short other; };
      struct H { V v; W w; V none; };
    };)");
  Writer w;
  w.cdr() << uint32_t{1} << 2.5 << int32_t{9} << int16_t{-3} << uint32_t{0};
  const json expected = json::parse(
      R"({"v": {"_d": "NUM", "num": 2.5}, "w": {"_d": 9, "other": -3}, "none": {"_d": "NONE"}})");
  EXPECT_EQ(decode(r, "u::H", w.bytes()), expected);
  EXPECT_EQ(sch::encode_cdr(r, "u::H", expected), w.bytes());
  Writer one;
  one.cdr() << uint32_t{2} << std::string("hi") << int32_t{1} << uint8_t{7} << uint32_t{0};
  EXPECT_EQ(decode(r, "u::H", one.bytes())["w"], json({{"_d", 1}, {"one", 7}}));
  EXPECT_EQ(decode(r, "u::H", one.bytes())["v"], json({{"_d", "TEXT"}, {"text", "hi"}}));
}

TEST(CdrDecode, refuses_types_it_cannot_decode_with_schema_errors) {
  const auto r = sch::TypeRegistry::from_idl(R"(
    @appendable struct A { long x; };
    @mutable struct M { long x; };
    struct O { @optional long x; };
    struct Later;
    struct F { sequence<Later> l; };
    struct Holder { A a; };)");
  const std::vector<uint8_t> bytes = le({1, 0, 0, 0, 0, 0, 0, 0});
  const auto message = [&](const std::string& type) {
    try {
      decode(r, type, bytes);
    } catch (const sch::CdrError& e) {
      return std::string("CdrError: ") + e.what();
    } catch (const sch::SchemaError& e) {
      return std::string(e.what());
    }
    return std::string("decoded");
  };
  EXPECT_EQ(message("A"),
            "A: A is @appendable: only @final types in plain CDR (XCDR1) are decoded");
  EXPECT_EQ(message("M"), "M: M is @mutable: only @final types in plain CDR (XCDR1) are decoded");
  EXPECT_EQ(message("Holder"),
            "Holder.a: A is @appendable: only @final types in plain CDR (XCDR1) are decoded");
  EXPECT_EQ(message("O"), "O.x: @optional members are not supported");
  EXPECT_EQ(message("F"), "F.l[0]: Later is only forward-declared in the schema");
  EXPECT_EQ(decode(r, "F", le({0, 0, 0, 0})), json({{"l", json::array()}}));
  EXPECT_EQ(message("Nope"), "no type 'Nope' in the schema (it has A, M, O, F, Holder)");
}

TEST(CdrDecode, message_decoder_parses_once_and_decodes_many) {
  const sch::MessageDecoder decoder(kAllIdl, "t/All");
  EXPECT_EQ(decoder.type_name(), "t::All");
  for (int i = 0; i < 3; ++i) {
    const auto b = all_payload(i % 2 == 1);
    EXPECT_EQ(decoder.decode(b.data(), b.size()), kAllJson);
  }
  const auto bytes = all_payload(false);
  const auto ordered = decoder.decode_ordered(bytes.data(), bytes.size());
  EXPECT_EQ(ordered.begin().key(), "b");
  EXPECT_EQ((--ordered.end()).key(), "grid");
  EXPECT_THROW(sch::MessageDecoder("struct {", "X"), sch::IdlError);
  EXPECT_THROW(sch::MessageDecoder(kAllIdl, "t::Missing"), sch::SchemaError);
}

TEST(CdrDecode, field_helper_walks_members_and_indexes) {
  const json& j = kAllJson;
  EXPECT_EQ(*sch::find_field(j, "inner.tag"), "abc");
  EXPECT_EQ(*sch::find_field(j, "items[1].blob[0]"), 255);
  EXPECT_EQ(*sch::find_field(j, "grid[1][2]"), 6);
  EXPECT_EQ(sch::find_field(j, ""), &j);
  for (const char* bad : {"nope", "items[9]", "items[x]", ".inner", "inner..tag", "grid[1]x",
                          "grid[]", "inner.tag.more", "items[1"}) {
    EXPECT_EQ(sch::find_field(j, bad), nullptr) << bad;
  }
  EXPECT_EQ(sch::as_double(*sch::find_field(j, "d")), -2.75);
  EXPECT_TRUE(std::isinf(sch::as_double(json("-Infinity"))));
  EXPECT_THROW(sch::as_double(json("nan")), sch::SchemaError);
}

TEST(CdrEncode, names_the_field_of_a_value_that_does_not_fit) {
  const auto r = all();
  const auto error = [&](const std::string& pointer, const json& value) {
    json j = kAllJson;
    if (value.is_discarded()) {
      j.erase(pointer);
    } else {
      j[json::json_pointer(pointer)] = value;
    }
    try {
      sch::encode_cdr(r, "t::All", j);
    } catch (const sch::CdrError& e) {
      return std::string("CdrError: ") + e.what();
    } catch (const sch::SchemaError& e) {
      return std::string(e.what());
    }
    return std::string("encoded");
  };
  EXPECT_EQ(error("b", json::value_t::discarded), "t::All.b: missing");
  EXPECT_EQ(error("/extra", 1), "t::All: unknown member 'extra' of t::All");
  EXPECT_EQ(error("/u8", 300), "t::All.u8: 300 does not fit uint8");
  EXPECT_EQ(error("/i8", -129), "t::All.i8: -129 does not fit int8");
  EXPECT_EQ(error("/ull", -1), "t::All.ull: -1 does not fit unsigned long long");
  EXPECT_EQ(error("/l", 1.5), "t::All.l: expected an integer (long), found 1.5");
  EXPECT_EQ(error("/f", 1e39), "t::All.f: 1e+39 does not fit float");
  EXPECT_EQ(error("/d", "nan"),
            "t::All.d: expected a number, \"NaN\", \"Infinity\" or \"-Infinity\", found \"nan\"");
  EXPECT_EQ(error("/inner/tag", "nine char"),
            "t::All.inner.tag: string of 9 bytes exceeds its bound 8");
  EXPECT_EQ(error("/items", json::parse(R"([{"tag":"a","blob":[]},{"tag":"a","blob":[]},
                                            {"tag":"a","blob":[]},{"tag":"a","blob":[]}])")),
            "t::All.items: sequence of 4 elements exceeds its bound 3");
  EXPECT_EQ(error("/grid/1", json::array({1, 2})),
            "t::All.grid[1]: expected an array of 3 elements, found [1,2]");
  EXPECT_EQ(error("/mode", "MAYBE"), "t::All.mode: \"MAYBE\" is not an enumerator of t::Mode");
  EXPECT_EQ(error("/c", "ab"),
            "t::All.c: expected a string of one character (up to U+255), found \"ab\"");
  EXPECT_EQ(error("/inner/blob/0", true),
            "t::All.inner.blob[0]: expected an integer (octet), "
            "found true");
  EXPECT_EQ(error("/b", 1), "t::All.b: expected true or false, found 1");
  EXPECT_THROW(sch::encode_cdr(r, "t::Nope", kAllJson), sch::SchemaError);
  // Enumerators by value are accepted too; NaN and infinities by their strings.
  json j = kAllJson;
  j["mode"] = 7;
  j["d"] = "-Infinity";
  const auto bytes = sch::encode_cdr(r, "t::All", j);
  const json back = sch::decode_cdr(r, "t::All", bytes.data(), bytes.size());
  EXPECT_EQ(back["mode"], "AUTO");
  EXPECT_EQ(back["d"], "-Infinity");
}
