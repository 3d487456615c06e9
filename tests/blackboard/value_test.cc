#include "blackboard/value.h"

#include <gtest/gtest.h>

namespace aex::blackboard {
namespace {

using geometry::Vec3;

void ExpectRoundTrip(const Value& v) {
  const std::string text = ToJson(v);
  Result<Value> back = FromJson(TypeOf(v), text);
  ASSERT_TRUE(back.ok()) << back.status().ToString();
  EXPECT_EQ(ToJson(*back), text);
  EXPECT_EQ(TypeOf(*back), TypeOf(v));
}

TEST(ValueTest, EveryTypeRoundTripsThroughItsStoredForm) {
  ExpectRoundTrip(int64_t{3});
  ExpectRoundTrip(0.0254);
  ExpectRoundTrip(std::string("planar"));
  ExpectRoundTrip(Vec3(0.1, -0.2, 0.3));
  ExpectRoundTrip(std::vector<Vec3>{{0, 0, 0}, {1, 2, 3}});
  ExpectRoundTrip(geometry::Box3(Vec3(0, 0, 0), Vec3(0.1, 0.2, 0.3)));
  ExpectRoundTrip(*geometry::Plane::Create(Vec3(0, 1, 1), 0.5));
  ExpectRoundTrip(geometry::Segment3{Vec3(0, 0, 0), Vec3(0.04, 0, 0)});
  ExpectRoundTrip(std::vector<EntityId>{3, 4, 9});
  ExpectRoundTrip(JsonText{R"({"planes":[1,2],"note":"x"})"});
}

TEST(ValueTest, StoredFormsAreReadableJson) {
  EXPECT_EQ(ToJson(Vec3(1, 2, 3)), "[1.0,2.0,3.0]");
  EXPECT_EQ(ToJson(*geometry::Plane::Create(Vec3(0, 0, 2), 0.1)),
            R"({"normal":[0.0,0.0,1.0],"offset":0.05})");
  EXPECT_EQ(ToJson(geometry::Box3(Vec3(0, 0, 0), Vec3(1, 1, 1))),
            R"({"max":[1.0,1.0,1.0],"min":[0.0,0.0,0.0]})");
}

TEST(ValueTest, MalformedStoredFormsNameWhatWasExpected) {
  EXPECT_EQ(FromJson(ValueType::kPoint, "[1, 2]").status().message(),
            "a point value: expected an array of three numbers, got [1,2]");
  EXPECT_EQ(FromJson(ValueType::kCount, "1.5").status().message(),
            "a count value: expected an integer");
  EXPECT_EQ(FromJson(ValueType::kPlane, R"({"normal": [0, 0, 0], "offset": 1})").status().code(),
            StatusCode::kInvalidArgument);
  EXPECT_FALSE(FromJson(ValueType::kJson, "{oops").ok());
}

TEST(ValueTest, ValidateRefusesNonFiniteAndEmptyValues) {
  EXPECT_FALSE(Validate(Value(std::nan(""))).ok());
  EXPECT_FALSE(Validate(Value(Vec3(0, INFINITY, 0))).ok());
  EXPECT_FALSE(Validate(Value(geometry::Box3())).ok());
  EXPECT_FALSE(Validate(Value(std::vector<EntityId>{0})).ok());
  EXPECT_FALSE(Validate(Value(JsonText{"[1,"})).ok());
  EXPECT_TRUE(Validate(Value(int64_t{0})).ok());
}

}  // namespace
}  // namespace aex::blackboard
