#include <gtest/gtest.h>

#include <string>

#include "sbnav/recorder/schema/types.hpp"

namespace sch = sbnav::recorder::schema;
using sch::TypeKind;

namespace {

sch::TypeRegistry parse(const std::string& idl) { return sch::TypeRegistry::from_idl(idl); }

const sch::Member& member(const sch::StructDef* s, const std::string& name) {
  for (const auto& m : s->members) {
    if (m.name == name) return m;
  }
  throw std::runtime_error("no member " + name);
}

struct ParseFailure {
  std::string idl;
  uint32_t line;
  uint32_t column;
  std::string message_part;
};

void expect_failure(const ParseFailure& f) {
  SCOPED_TRACE(f.idl);
  try {
    parse(f.idl);
    ADD_FAILURE() << "parsed, expected an error containing: " << f.message_part;
  } catch (const sch::IdlError& e) {
    EXPECT_EQ(e.line(), f.line) << e.what();
    EXPECT_EQ(e.column(), f.column) << e.what();
    EXPECT_NE(e.message().find(f.message_part), std::string::npos) << e.what();
    EXPECT_EQ(std::string(e.what()).rfind(
                  std::to_string(f.line) + ":" + std::to_string(f.column) + ": ", 0),
              0u)
        << e.what();
  }
}

}  // namespace

TEST(IdlParser, parses_every_primitive_type_with_its_wire_size) {
  const auto r = parse(R"(
    struct P {
      boolean b; octet o; char c; wchar w; short s; unsigned short us; long l;
      unsigned long ul; long long ll; unsigned long long ull; float f; double d;
      int8 i8; uint8 u8; int16 i16; uint16 u16; int32 i32; uint32 u32; int64 i64; uint64 u64;
      string str;
    };)");
  const auto* p = r.find_struct("P");
  ASSERT_NE(p, nullptr);
  const std::vector<std::pair<std::string, TypeKind>> expected = {
      {"b", TypeKind::boolean},  {"o", TypeKind::octet},    {"c", TypeKind::char8},
      {"w", TypeKind::wchar},    {"s", TypeKind::int16},    {"us", TypeKind::uint16},
      {"l", TypeKind::int32},    {"ul", TypeKind::uint32},  {"ll", TypeKind::int64},
      {"ull", TypeKind::uint64}, {"f", TypeKind::float32},  {"d", TypeKind::float64},
      {"i8", TypeKind::int8},    {"u8", TypeKind::uint8},   {"i16", TypeKind::int16},
      {"u16", TypeKind::uint16}, {"i32", TypeKind::int32},  {"u32", TypeKind::uint32},
      {"i64", TypeKind::int64},  {"u64", TypeKind::uint64}, {"str", TypeKind::string}};
  ASSERT_EQ(p->members.size(), expected.size());
  for (std::size_t i = 0; i < expected.size(); ++i) {
    EXPECT_EQ(p->members[i].name, expected[i].first);
    EXPECT_EQ(p->members[i].type->kind, expected[i].second) << expected[i].first;
  }
  // 1+1+1+4+2+2+4+4+8+8+4+8 + 1+1+2+2+4+4+8+8 + 4 (string length) = 81
  EXPECT_EQ(p->min_size_bytes, 81u);
  EXPECT_TRUE(p->defined);
  EXPECT_FALSE(p->keyed);
  EXPECT_EQ(p->extensibility, sch::Extensibility::final_type);
}

TEST(IdlParser, parses_sequences_bounded_strings_and_multidimensional_arrays) {
  const auto r = parse(R"(
    module m {
      const long N = 3;
      struct S {
        sequence<double> free;
        sequence<string<8>, 2 * N> names;
        sequence<sequence<long, 2>> nested;   // '>>' closes two sequences
        double cov[N][N + 1];
        string<64> label;
      };
    };)");
  const auto* s = r.find_struct("m::S");
  ASSERT_NE(s, nullptr);
  const auto& free = *member(s, "free").type;
  EXPECT_EQ(free.kind, TypeKind::sequence);
  EXPECT_EQ(free.bound, 0u);
  EXPECT_EQ(free.element->kind, TypeKind::float64);
  const auto& names = *member(s, "names").type;
  EXPECT_EQ(names.bound, 6u);
  EXPECT_EQ(names.element->kind, TypeKind::string);
  EXPECT_EQ(names.element->bound, 8u);
  const auto& nested = *member(s, "nested").type;
  EXPECT_EQ(nested.element->kind, TypeKind::sequence);
  EXPECT_EQ(nested.element->bound, 2u);
  EXPECT_EQ(nested.element->element->kind, TypeKind::int32);
  const auto& cov = *member(s, "cov").type;
  EXPECT_EQ(cov.kind, TypeKind::array);
  EXPECT_EQ(cov.dims, (std::vector<uint32_t>{3, 4}));
  EXPECT_EQ(cov.element_count, 12u);
  EXPECT_EQ(member(s, "label").type->bound, 64u);
  EXPECT_EQ(s->min_size_bytes, 4u + 4u + 4u + 96u + 4u);
}

TEST(IdlParser, resolves_scoped_names_relative_to_the_enclosing_modules) {
  const auto r = parse(R"(
    struct Point { double x; };                 // ::Point
    module a {
      struct Point { float x; };                // a::Point shadows ::Point inside a
      module b {
        struct UsesInner { Point p; };          // a::Point
        struct UsesGlobal { ::Point p; };       // ::Point
        struct UsesQualified { a::Point p; b::UsesInner q; };
      };
    };
    struct Outside { a::b::UsesInner u; Point p; };)");
  EXPECT_EQ(member(r.find_struct("a::b::UsesInner"), "p").type->structure->name, "a::Point");
  EXPECT_EQ(member(r.find_struct("a::b::UsesGlobal"), "p").type->structure->name, "Point");
  EXPECT_EQ(member(r.find_struct("a::b::UsesQualified"), "q").type->structure->name,
            "a::b::UsesInner");
  EXPECT_EQ(member(r.find_struct("Outside"), "p").type->structure->name, "Point");
  EXPECT_EQ(r.message_type_names(),
            (std::vector<std::string>{"Point", "a::Point", "a::b::UsesInner", "a::b::UsesGlobal",
                                      "a::b::UsesQualified", "Outside"}));
}

TEST(IdlParser, accepts_the_spellings_tools_use_for_type_names) {
  const auto r = parse("module pkg { module msg { struct T { long x; }; }; };");
  for (const char* name : {"pkg::msg::T", "::pkg::msg::T", "pkg/msg/T", "pkg::msg::dds_::T_"}) {
    EXPECT_NE(r.find_struct(name), nullptr) << name;
  }
  EXPECT_EQ(r.find_struct("pkg::msg::T_"), nullptr);
  EXPECT_EQ(r.find_struct("T"), nullptr);
  EXPECT_EQ(sch::normalize_type_name("a::dds_::B_"), "a::B");
  EXPECT_EQ(sch::normalize_type_name("dds_::B_"), "dds_::B_");
}

TEST(IdlParser, evaluates_constant_expressions_and_keeps_typed_constants) {
  const auto r = parse(R"(
    module k {
      const unsigned long HEX = 0x10;
      const long OCT = 010;
      const long long NEG = -(HEX << 2) + OCT % 3;     // -64 + 2
      const unsigned long long BIG = 0xFFFFFFFFFFFFFFFF;
      const long MASK = (0xF0 | 0x0F) & ~0x3 ^ 1;       // ((0xFF) & ~3) ^ 1 = 0xFD
      const double HALF = 1 / 2.0;
      const float SMALL = 2.5e-3;
      const boolean YES = TRUE;
      const string NAME = "sb" "nav\t\x41";
      const char C = 'z';
      const octet O = 255;
      module inner { const long SHIFTED = HEX >> 2; };
      struct S { string<inner::SHIFTED> s; };
    };)");
  const auto& c = r.constants();
  EXPECT_EQ(c.at("k::HEX"), 16);
  EXPECT_EQ(c.at("k::OCT"), 8);
  EXPECT_EQ(c.at("k::NEG"), -62);
  EXPECT_EQ(c.at("k::BIG").get<uint64_t>(), 0xFFFFFFFFFFFFFFFFull);
  EXPECT_EQ(c.at("k::MASK"), 0xFD);
  EXPECT_EQ(c.at("k::HALF"), 0.5);
  EXPECT_EQ(c.at("k::SMALL"), 2.5e-3);
  EXPECT_EQ(c.at("k::YES"), true);
  EXPECT_EQ(c.at("k::NAME"), "sbnav\tA");
  EXPECT_EQ(c.at("k::C"), "z");
  EXPECT_EQ(c.at("k::O"), 255);
  EXPECT_EQ(c.at("k::inner::SHIFTED"), 4);
  EXPECT_EQ(member(r.find_struct("k::S"), "s").type->bound, 4u);
}

TEST(IdlParser, typedefs_alias_types_and_arrays) {
  const auto r = parse(R"(
    module geometry { typedef double double__9[9]; typedef sequence<octet, 16> Blob;
      typedef double__9 Pair[2]; };
    struct T { geometry::double__9 cov; geometry::Blob blob; geometry::Pair pair; };)");
  const auto* t = r.find_struct("T");
  EXPECT_EQ(member(t, "cov").type->dims, (std::vector<uint32_t>{9}));
  EXPECT_EQ(member(t, "blob").type->kind, TypeKind::sequence);
  EXPECT_EQ(member(t, "blob").type->bound, 16u);
  const auto& pair = *member(t, "pair").type;
  EXPECT_EQ(pair.dims, (std::vector<uint32_t>{2}));
  EXPECT_EQ(pair.element->dims, (std::vector<uint32_t>{9}));
  EXPECT_NE(r.find_type("geometry::Blob"), nullptr);
}

TEST(IdlParser, enums_number_enumerators_in_order_or_by_value_annotation) {
  const auto r = parse(R"(
    enum Color { RED, GREEN, @value(10) BLUE, CYAN, };
    const Color FAVOURITE = BLUE;
    struct S { Color c; };)");
  const auto* e = r.find_enum("Color");
  ASSERT_NE(e, nullptr);
  ASSERT_EQ(e->enumerators.size(), 4u);
  EXPECT_EQ(e->enumerators[0].value, 0u);
  EXPECT_EQ(e->enumerators[1].value, 1u);
  EXPECT_EQ(e->enumerators[2].value, 10u);
  EXPECT_EQ(e->enumerators[3].value, 11u);
  EXPECT_EQ(e->find(11)->name, "CYAN");
  EXPECT_EQ(r.constants().at("FAVOURITE"), "BLUE");
  EXPECT_EQ(member(r.find_struct("S"), "c").type->enumeration, e);
}

TEST(IdlParser, parses_unions_with_enum_and_integer_discriminators) {
  const auto r = parse(R"(
    enum Kind { NONE, RANGE, NAME };
    union ByKind switch (Kind) {
      case RANGE: double range_m;
      case NAME: case NONE: string name;
    };
    union ByNumber switch (unsigned short) {
      case 1: case 2: long small;
      case 0xFFFF: octet max;
      default: boolean other;
    };
    struct Holder { ByKind k; ByNumber n; };)");
  const auto* k = r.find_union("ByKind");
  ASSERT_NE(k, nullptr);
  EXPECT_EQ(k->discriminator->kind, TypeKind::enumeration);
  ASSERT_EQ(k->cases.size(), 2u);
  EXPECT_EQ(k->cases[1].labels, (std::vector<int64_t>{2, 0}));
  EXPECT_EQ(k->select(1)->member.name, "range_m");
  EXPECT_EQ(k->select(7), nullptr);
  const auto* n = r.find_union("ByNumber");
  EXPECT_EQ(n->select(0xFFFF)->member.name, "max");
  EXPECT_EQ(n->select(3)->member.name, "other");
  EXPECT_EQ(member(r.find_struct("Holder"), "n").type->union_def, n);
  EXPECT_EQ(r.message_type_names(), (std::vector<std::string>{"ByKind", "ByNumber", "Holder"}));
}

TEST(IdlParser, inheritance_puts_base_members_first_and_key_marks_the_type_keyed) {
  const auto r = parse(R"(
    struct Base { @key unsigned long id; };
    struct Derived : Base { double v; };
    struct Plain { @key(FALSE) long x; };)");
  const auto* d = r.find_struct("Derived");
  ASSERT_NE(d->base, nullptr);
  EXPECT_EQ(d->base->name, "Base");
  EXPECT_TRUE(d->keyed);
  EXPECT_EQ(d->min_size_bytes, 12u);
  EXPECT_TRUE(r.find_struct("Base")->members[0].key);
  EXPECT_FALSE(r.find_struct("Plain")->keyed);
}

TEST(IdlParser, extensibility_annotations_are_recorded_and_others_ignored) {
  const auto r = parse(R"(
    @appendable struct A { long x; };
    @mutable struct M { long x; };
    @extensibility(APPENDABLE) struct E { long x; };
    @final @topic @verbatim(language="comment", text="a (b), c") struct F {
      @default(value=1.5) @range(min=0, max=2) double x;
      @optional long maybe;
      @non_serialized long local;
    };
    #pragma keylist F x
  )");
  EXPECT_EQ(r.find_struct("A")->extensibility, sch::Extensibility::appendable);
  EXPECT_EQ(r.find_struct("M")->extensibility, sch::Extensibility::mutable_type);
  EXPECT_EQ(r.find_struct("E")->extensibility, sch::Extensibility::appendable);
  const auto* f = r.find_struct("F");
  EXPECT_EQ(f->extensibility, sch::Extensibility::final_type);
  EXPECT_TRUE(member(f, "maybe").optional);
  EXPECT_TRUE(member(f, "local").non_serialized);
  EXPECT_EQ(f->min_size_bytes, 12u);  // the @non_serialized member is not on the wire
}

TEST(IdlParser, forward_declared_structs_can_be_sequence_elements_only) {
  const auto r = parse(R"(
    struct Node;
    struct Tree { sequence<Node> roots; };
    struct Node { long value; sequence<Node> children; };)");
  EXPECT_TRUE(r.find_struct("Node")->defined);
  EXPECT_EQ(member(r.find_struct("Tree"), "roots").type->element->structure, r.find_struct("Node"));
  const auto never = parse("struct Later; struct Uses { sequence<Later> l; };");
  EXPECT_FALSE(never.find_struct("Later")->defined);
}

TEST(IdlParser, skips_comments_and_escapes_identifiers) {
  const auto r = parse(
      "// line comment\n/* block\n comment */ struct /* here too */ S {\n"
      "  long _module; // escaped keyword\n  long _plain;\n};");
  const auto* s = r.find_struct("S");
  ASSERT_NE(s, nullptr);
  EXPECT_EQ(s->members[0].name, "module");
  EXPECT_EQ(s->members[1].name, "plain");
  EXPECT_TRUE(parse("").message_type_names().empty());
  EXPECT_TRUE(parse("  // nothing\n").message_type_names().empty());
}

TEST(IdlParser, reports_errors_with_line_and_column) {
  const std::vector<ParseFailure> failures = {
      {"#include \"other.idl\"\nstruct A { long x; };", 1, 1, "schema is not self-contained"},
      {"  #include <b.idl>", 1, 3, "#include <b.idl>"},
      {"#define X 1", 1, 1, "#define is not supported"},
      {"struct A {\n  long double x;\n};", 2, 3, "long double is not supported"},
      {"struct A { wstring s; };", 1, 12, "wstring is not supported"},
      {"struct A {\n  Missing m;\n};", 2, 3, "unknown type 'Missing'"},
      {"struct A { long x }; ", 1, 19, "expected ';'"},
      {"struct A { long x; }", 1, 21, "expected ';' after a definition, found end of input"},
      {"struct A { long x; };\n  /* never closed", 2, 3, "unterminated /* comment"},
      {"struct A { long x; short x; };", 1, 26, "duplicate member 'x'"},
      {"struct A { long x; };\nstruct A { long y; };", 2, 8, "already declared at 1:8"},
      {"struct A { A inner; };", 1, 12, "'A' is not defined yet"},
      {"struct A { long struct; };", 1, 17, "'struct' is an IDL keyword"},
      {"union U switch (double) { case 1: long x; };", 1, 17, "discriminator"},
      {"struct A { long x[0]; };", 1, 19, "array dimension must be an integer in 1.."},
      {"struct A { string<-1> s; };", 1, 19, "string bound must be"},
      {"struct A { sequence<long, 0> s; };", 1, 27, "sequence bound must be"},
      {"const long long X = 0x7FFFFFFFFFFFFFFF * 4;", 1, 40, "overflows 64 bits"},
      {"const long long X = 1 / (2 - 2);", 1, 23, "division by zero"},
      {"const octet X = 300;", 1, 17, "does not fit octet"},
      {"struct A { map<long, long> m; };", 1, 12, "'map' is not supported"},
      {"interface I { };", 1, 1, "'interface' is not supported"},
      {"enum E { A, B, A };", 1, 16, "duplicate enumerator 'A'"},
      {"enum E { A, @value(0) B };", 1, 23, "repeats the value 0"},
      {"enum E { };", 1, 6, "has no enumerators"},
      {"struct A {\n\tlong $x;\n};", 2, 7, "unexpected '$'"},
      {"const string S = L\"wide\";", 1, 18, "wide string"},
      {"const string S = \"open;", 1, 18, "unterminated string literal"},
      {"struct A { fixed<5,2> f; };", 1, 12, "'fixed' is not supported"},
      {"const long X = 12abc;", 1, 16, "bad number literal"},
      {"struct B : Nope { long x; };", 1, 12, "is not a struct"},
      {"module m { struct A { long x; }; ", 1, 34, "expected '}' to close module"},
      {"union U switch (long) { case 1: long a; case 1: long b; };", 1, 46, "duplicate case label"},
      {"@annotation MyAnn { long x; };", 1, 1, "annotation declarations are not supported"},
      {"struct A { long x; };\n\n   @key(3) struct B { long y; };", 3, 9, "TRUE or FALSE"},
      {"const long X = Y;", 1, 16, "unknown constant 'Y'"},
      {"struct A { string<N> s; };", 1, 19, "unknown constant 'N'"},
      {"struct A { long long x; unsigned y; };", 1, 34, "expected 'short' or 'long'"},
  };
  for (const auto& f : failures) expect_failure(f);
}

TEST(IdlParser, refuses_deep_nesting_without_exhausting_the_stack) {
  std::string seq;
  for (int i = 0; i < 5000; ++i) seq += "sequence<";
  expect_failure({"struct A { " + seq, 1, 12 + 9 * 100, "nesting deeper than 100 levels"});
  std::string parens(5000, '(');
  expect_failure({"const long X = " + parens, 1, 16 + 100, "nesting deeper than 100 levels"});
  std::string modules;
  for (int i = 0; i < 5000; ++i) modules += "module m {";
  EXPECT_THROW(parse(modules), sch::IdlError);
  std::string minus(5000, '-');
  EXPECT_THROW(parse("const long X = " + minus + "1;"), sch::IdlError);
}

TEST(IdlParser, refuses_garbage_with_idl_errors_only) {
  uint64_t state = 0x9E3779B97F4A7C15ull;
  const std::string alphabet = "struct module long {};<>[]:,@#\"'/*0x9 sequence string A b";
  for (int n = 0; n < 3000; ++n) {
    std::string text;
    const int len = 1 + n % 60;
    for (int i = 0; i < len; ++i) {
      state = state * 6364136223846793005ull + 1442695040888963407ull;
      text += alphabet[(state >> 33) % alphabet.size()];
    }
    try {
      parse(text);
    } catch (const sch::IdlError&) {
    }
  }
}
