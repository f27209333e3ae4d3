// The archive on its own (docs/formats.md): a declared struct is read
// strictly, written back, and described as a schema, all from one
// Serialize; every error names the file and the field's path.
#include "io/json_archive.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <optional>
#include <string>
#include <vector>

namespace fassmc {
namespace {

struct Inner {
  double gain = 1.5;
  template <class Archive>
  void Serialize(Archive* a) {
    a->Visit(FASSMC_FIELD(gain, "a gain").Positive("gain"));
  }
};

struct Outer {
  std::string name = "first";
  int count = 3;
  std::vector<double> values;
  std::optional<Inner> inner;
  std::vector<Inner> list;
  template <class Archive>
  void Serialize(Archive* a) {
    a->Visit(FASSMC_FIELD(name, "what it is called"));
    a->Visit(FASSMC_FIELD(count, "how many"));
    a->Visit(FASSMC_FIELD(values, "some numbers"));
    a->Visit(FASSMC_FIELD(inner, "an optional section"));
    a->Visit(FASSMC_FIELD(list, "a list of sections"));
  }
};

Outer Read(const nlohmann::json& j) {
  Outer o;
  ReadFields(JsonReader(j, "F.json", ""), &o);
  return o;
}

// The one line main() prints for the error `f` throws.
template <class F>
std::string ErrorOf(F&& f) {
  try {
    f();
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "no error";
}

TEST(JsonArchive, MissingKeysKeepTheDeclaredDefaults) {
  const Outer o = Read(nlohmann::json::object());
  EXPECT_EQ(o.name, "first");
  EXPECT_EQ(o.count, 3);
  EXPECT_TRUE(o.values.empty());
  EXPECT_FALSE(o.inner.has_value());
}

TEST(JsonArchive, ReadsEveryKindOfField) {
  const Outer o = Read({{"name", "x"}, {"count", 7}, {"values", {1.0, 2.5}}, {"inner", {{"gain", 4.0}}},
                        {"list", {{{"gain", 2.0}}, nlohmann::json::object()}}});
  EXPECT_EQ(o.name, "x");
  EXPECT_EQ(o.count, 7);
  EXPECT_EQ(o.values, (std::vector<double>{1.0, 2.5}));
  ASSERT_TRUE(o.inner.has_value());
  EXPECT_EQ(o.inner->gain, 4.0);
  ASSERT_EQ(o.list.size(), 2u);
  EXPECT_EQ(o.list[0].gain, 2.0);
  EXPECT_EQ(o.list[1].gain, 1.5);  // the element's own default
}

TEST(JsonArchive, AnUnknownKeyIsAnErrorNamingItsPath) {
  EXPECT_NE(ErrorOf([] { Read({{"nmae", "x"}}); }).find("F.json: nmae"), std::string::npos);
  const std::string nested = ErrorOf([] { Read({{"inner", {{"gian", 1.0}}}}); });
  EXPECT_NE(nested.find("F.json: inner.gian"), std::string::npos) << nested;
  const std::string element = ErrorOf([] { Read({{"list", {nlohmann::json::object(), {{"x", 1}}}}}); });
  EXPECT_NE(element.find("list[1].x"), std::string::npos) << element;
}

TEST(JsonArchive, AWrongTypeSaysWhatWasExpectedAndWhatCame) {
  const std::string e = ErrorOf([] { Read({{"count", "three"}}); });
  EXPECT_NE(e.find("F.json: count:"), std::string::npos) << e;
  EXPECT_NE(e.find("a string"), std::string::npos) << e;
  EXPECT_NE(ErrorOf([] { Read({{"count", 2.5}}); }), "no error");  // not a whole number
  EXPECT_NE(ErrorOf([] { Read({{"values", {1.0, "two"}}}); }).find("values"), std::string::npos);
}

TEST(JsonArchive, WritingAndReadingBackGivesTheSameStruct) {
  Outer o;
  o.name = "y";
  o.count = -2;
  o.values = {0.1, 1e-300, 12345.678901234567};
  o.inner = Inner{0.25};
  o.list = {Inner{3.0}};
  const nlohmann::json j = WriteFields(o);
  const Outer back = Read(j);
  EXPECT_EQ(back.name, o.name);
  EXPECT_EQ(back.count, o.count);
  EXPECT_EQ(back.values, o.values);  // every digit: doubles round-trip
  ASSERT_TRUE(back.inner.has_value());
  EXPECT_EQ(back.inner->gain, 0.25);
  EXPECT_EQ(WriteFields(back), j);
}

TEST(JsonArchive, TheWriterLeavesOutWhatWasNotGiven) {
  const nlohmann::json j = WriteFields(Outer());
  EXPECT_FALSE(j.contains("values"));  // an empty array
  EXPECT_FALSE(j.contains("inner"));   // an empty optional
  EXPECT_EQ(j.at("count"), 3);
}

TEST(JsonArchive, TheSchemaComesFromTheSameDeclaration) {
  const nlohmann::json s = SchemaOf<Outer>();
  EXPECT_EQ(s.at("additionalProperties"), false);
  for (const char* key : {"name", "count", "values", "inner", "list"}) {
    ASSERT_TRUE(s.at("properties").contains(key)) << key;
  }
  EXPECT_EQ(s.at("properties").at("count").at("default"), 3);
  EXPECT_EQ(s.at("properties").at("name").at("description"), "what it is called");
  // The nested section's own declaration, with its constraint.
  const std::string inner = s.at("properties").at("inner").dump();
  EXPECT_NE(inner.find("\"gain\""), std::string::npos) << inner;
  EXPECT_NE(inner.find("inimum"), std::string::npos) << inner;
}

class JsonFileTest : public ::testing::Test {
 protected:
  std::string Write(const std::string& text) {
    const std::string path = (std::filesystem::temp_directory_path() /
                              ("fassmc_archive_" + std::to_string(::getpid()) + "_" + std::to_string(n_++) + ".json"))
                                 .string();
    std::ofstream(path) << text;
    paths_.push_back(path);
    return path;
  }
  void TearDown() override {
    for (const std::string& p : paths_) std::filesystem::remove(p);
  }

 private:
  int n_ = 0;
  std::vector<std::string> paths_;
};

TEST_F(JsonFileTest, ARepeatedKeyIsAnErrorNotALastOneWins) {
  const std::string path = Write(R"({"plant": {"m_p": 0.5, "m_p": 0.7}})");
  const std::string e = ErrorOf([&] { ReadJsonFile(path); });
  EXPECT_NE(e.find("plant.m_p"), std::string::npos) << e;
  EXPECT_NE(e.find("duplicate key"), std::string::npos) << e;
}

TEST_F(JsonFileTest, NestingDeeperThanTheLimitIsAnError) {
  const std::string path = Write(std::string(100, '[') + std::string(100, ']'));
  EXPECT_NE(ErrorOf([&] { ReadJsonFile(path); }).find("nested deeper"), std::string::npos);
}

TEST_F(JsonFileTest, NotJsonAndAMissingFileNameTheFile) {
  const std::string path = Write("{\"a\": ");
  EXPECT_NE(ErrorOf([&] { ReadJsonFile(path); }).find(path), std::string::npos);
  EXPECT_NE(ErrorOf([] { ReadJsonFile("/nonexistent/x.json"); }).find("/nonexistent/x.json"), std::string::npos);
}

TEST_F(JsonFileTest, TheTextIsKeptForItsDigest) {
  const std::string text = "{\"a\": 1}\n";
  const JsonFile f = ReadJsonFile(Write(text));
  EXPECT_EQ(f.text, text);
  EXPECT_EQ(f.json.at("a"), 1);
}

}  // namespace
}  // namespace fassmc
