#include "scheduler/explanation.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

namespace aex::scheduler {
namespace {

using nlohmann::json;

std::string Quoted(std::string_view s) {
  std::string out;
  AppendJsonString(s, &out);
  return out;
}

std::string Number(double v) {
  std::string out;
  AppendJsonNumber(v, &out);
  return out;
}

// Decisions' explanations are read back by nlohmann::json (the report, the service, engineers'
// queries): what is written must be the text nlohmann::json writes for the same string.
TEST(ExplanationTest, StringsAreEscapedAsNlohmannJsonEscapesThem) {
  for (const std::string& s :
       {std::string("plain"), std::string(""), std::string("a \"quoted\" word"),
        std::string("back\\slash"), std::string("tab\tnew\nline\rfeed\fbell\b"),
        std::string("\x01 and \x1f"), std::string("30\xc2\xb0 slope"), std::string("end\\")}) {
    EXPECT_EQ(Quoted(s), json(s).dump()) << s;
    EXPECT_EQ(json::parse(Quoted(s)).get<std::string>(), s);
  }
}

TEST(ExplanationTest, NumbersReadBackExactlyAndKeepTheirFraction) {
  for (const double v : {0.0, 1.0, -2.0, 0.1, 0.30000000000000004, 1e-5, 123456.75, 1e20, -3.5e-12,
                         100.0, 1.0 / 3.0}) {
    const json read = json::parse(Number(v));
    ASSERT_TRUE(read.is_number_float()) << Number(v);
    EXPECT_EQ(read.get<double>(), v) << Number(v);
  }
  EXPECT_EQ(Number(1.0), "1.0");
  EXPECT_EQ(Number(0.25), "0.25");
  EXPECT_EQ(Number(std::numeric_limits<double>::quiet_NaN()), "null");
  EXPECT_EQ(Number(std::numeric_limits<double>::infinity()), "null");
}

TEST(ExplanationTest, AnActivationIsTheDocumentItsFieldsMake) {
  Activation a;
  a.knowledge_source = "range.view_faces";
  a.sensor = "range";
  a.target = 42;
  a.descriptor = "surface.plane";
  a.rating = 0.75;
  a.contributions = {{"cost", "3 moves \"aimed\"", 3.0}, {"rule:verify", "a face unmeasured", 2.5}};
  const json expected = {
      {"knowledge_source", "range.view_faces"},
      {"sensor", "range"},
      {"target", 42},
      {"descriptor", "surface.plane"},
      {"rating", 0.75},
      {"contributions",
       {{{"source", "cost"}, {"detail", "3 moves \"aimed\""}, {"value", 3.0}},
        {{"source", "rule:verify"}, {"detail", "a face unmeasured"}, {"value", 2.5}}}}};
  EXPECT_EQ(ActivationJson(a), expected);
  EXPECT_EQ(ActivationText(a), expected.dump());  // the same text, keys in the same order

  a.contributions.clear();
  EXPECT_EQ(ActivationJson(a)["contributions"], json::array());
}

TEST(ExplanationTest, AnObjectOfTextMembersIsWrittenWithItsKeysSorted) {
  JsonTextObject o;
  o.SetString("winner", "none");
  o.SetRaw("candidates", "[1,2]");
  o.SetString("mode", "auto");
  o.SetString("mode", "step");  // set again: replaced
  o.SetRaw("excluded", "[]");
  EXPECT_EQ(o.Text(), R"({"candidates":[1,2],"excluded":[],"mode":"step","winner":"none"})");
  EXPECT_EQ(json::parse(o.Text()).dump(), o.Text());
  EXPECT_EQ(JsonTextObject().Text(), "{}");
}

}  // namespace
}  // namespace aex::scheduler
