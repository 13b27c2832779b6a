#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include "posh/util/JsonWriter.h"

using posh::util::jsonString;
using posh::util::JsonWriter;

TEST(JsonWriter, EscapesQuotesBackslashesAndControlCharacters) {
  EXPECT_EQ(jsonString("say \"hi\""), R"("say \"hi\"")");
  EXPECT_EQ(jsonString("C:\\dir\\"), R"("C:\\dir\\")");
  EXPECT_EQ(jsonString("a\nb\tc\rd\be\ff"), R"("a\nb\tc\rd\be\ff")");
  EXPECT_EQ(jsonString(std::string("nul\0x", 5)), R"("nul\u0000x")");
  EXPECT_EQ(jsonString("\x01\x1f"), R"("\u0001\u001f")");
  EXPECT_EQ(jsonString("\x7f"), "\"\x7f\"");  // DEL needs no escape
  EXPECT_EQ(jsonString(""), R"("")");
}

TEST(JsonWriter, PassesUtf8Through) {
  const std::string text =
      "Gr\xc3\xbc\xc3\x9f"
      "e \xe2\x86\x92 \xf0\x9f\x9a\x80";  // Grüße → 🚀
  EXPECT_EQ(jsonString(text), "\"" + text + "\"");
}

TEST(JsonWriter, KeysAreEscapedLikeValues) {
  JsonWriter j;
  j.beginObject().key("a\"b").value("c\\d").endObject();
  EXPECT_EQ(j.str(), R"({"a\"b":"c\\d"})");
}

TEST(JsonWriter, NestsObjectsAndArraysCompactly) {
  JsonWriter j;
  j.beginObject();
  j.key("n").value(1);
  j.key("list").beginArray().value(true).value(false).null().beginArray().endArray();
  j.beginObject().endObject().endArray();
  j.key("inner").beginObject().key("x").value(std::int64_t{-3}).key("y").value("z").endObject();
  j.endObject();
  EXPECT_EQ(j.str(), R"({"n":1,"list":[true,false,null,[],{}],"inner":{"x":-3,"y":"z"}})");
}

TEST(JsonWriter, SpacedStyleAndLineBreaks) {
  JsonWriter j(JsonWriter::Style::Spaced);
  j.beginObject().key("a").value(1);
  j.lineBreak(1).key("b").beginArray();
  j.lineBreak(2).value(2);
  j.lineBreak(2).beginObject().key("c").value(3).key("d").value(4).endObject();
  j.lineBreak(1).endArray();
  j.lineBreak(1).key("e").beginArray().lineBreak(1).endArray();
  j.endObject();
  EXPECT_EQ(j.str(), "{\"a\": 1,\n \"b\": [\n  2,\n  {\"c\": 3, \"d\": 4}\n ],\n \"e\": [\n ]}");
}

TEST(JsonWriter, NonFiniteNumbersBecomeNull) {
  JsonWriter j;
  j.beginArray();
  j.value(std::numeric_limits<double>::quiet_NaN());
  j.value(std::numeric_limits<double>::infinity());
  j.value(-std::numeric_limits<double>::infinity(), 10);
  j.endArray();
  EXPECT_EQ(j.str(), "[null,null,null]");
}

TEST(JsonWriter, DoublesRoundTripOrUseTheDigitsAskedFor) {
  const double values[] = {0.1, 1.0 / 3.0, -2.5e-300, 1.7976931348623157e308, 123456789.0};
  for (const double v : values) {
    JsonWriter j;
    j.value(v);
    EXPECT_EQ(std::stod(j.str()), v) << j.str();
  }
  JsonWriter j;
  j.beginArray().value(0.1).value(0.1, 10).value(2.0).value(1.0 / 3.0, 4).endArray();
  EXPECT_EQ(j.str(), "[0.10000000000000001,0.1,2,0.3333]");
  EXPECT_THROW(JsonWriter().value(1.0, 0), std::invalid_argument);
  EXPECT_THROW(JsonWriter().value(1.0, 18), std::invalid_argument);
}

TEST(JsonWriter, IntegersAreExact) {
  JsonWriter j;
  j.beginArray().value(0).value(std::size_t{18446744073709551ULL});
  j.value(std::numeric_limits<std::int64_t>::min()).endArray();
  EXPECT_EQ(j.str(), "[0,18446744073709551,-9223372036854775808]");
}
