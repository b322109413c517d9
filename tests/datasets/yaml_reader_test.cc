// Core's YamlReader as the data-file readers use it: every problem collected with its line, in the
// order found; lookups that fail give neutral values and no second, dependent message.
#include "stereobench/yaml_reader.h"

#include "stereobench/error.h"

#include <gtest/gtest.h>

#include <string>

namespace stereobench {
namespace {

TEST(YamlReader, CollectsEveryProblemWithItsLine) {
  YamlReader yaml("c.yaml",
                  "fx: -2\n"         // 1
                  "fy: abc\n"        // 2
                  "width: 2.5\n"     // 3
                  "list: [1, x]\n"   // 4
                  "sub: {a: 1}\n");  // 5
  ASSERT_TRUE(yaml.ok());
  EXPECT_EQ(yaml.Positive(yaml.root(), "fx"), -2);
  EXPECT_EQ(yaml.Positive(yaml.root(), "fy"), 0);
  EXPECT_EQ(yaml.PositiveInt(yaml.root(), "width"), 0);
  EXPECT_EQ(yaml.Positive(yaml.root(), "baseline_m"), 0);
  EXPECT_EQ(yaml.Numbers(yaml.Need(yaml.root(), "list"), "list", 2, 2).size(), 2u);
  EXPECT_TRUE(yaml.Need(*yaml.root().Find("sub"), "b", "an integer").IsNull());
  const std::vector<std::string> expected = {
      "c.yaml:1: fx: expected a number > 0, got -2",
      "c.yaml:2: fy: expected a number, got 'abc'",
      "c.yaml:3: width: expected an integer > 0, got 2.5",
      "c.yaml: missing key 'baseline_m'",  // the top level has no line of its own
      "c.yaml:4: list: expected a number, got 'x'",
      "c.yaml:5: missing key 'b' (expected an integer)",
  };
  EXPECT_EQ(yaml.errors(), expected);
  try {
    yaml.ThrowIfErrors();
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), ErrorCode::kInput);
    std::string all;
    for (const std::string& m : expected) all += (all.empty() ? "" : "\n") + m;
    EXPECT_EQ(e.what(), all);
  }
}

TEST(YamlReader, SyntaxErrorsAndTheTopLevel) {
  YamlReader bad("s.yaml", "a: 1\nb: [1, 2\n");
  ASSERT_EQ(bad.errors().size(), 1u);
  EXPECT_EQ(bad.errors()[0].rfind("s.yaml:3: not valid YAML: ", 0), 0u) << bad.errors()[0];
  EXPECT_TRUE(bad.Need(bad.root(), "a").IsNull());
  EXPECT_EQ(bad.errors().size(), 1u);  // no cascade from the failed parse

  YamlReader list("l.yaml", "- 1\n- 2\n");
  EXPECT_EQ(list.errors(), std::vector<std::string>{"l.yaml:1: expected a YAML mapping at the "
                                                    "top level"});
  YamlReader any("l.yaml", "- 1\n- 2\n", /*require_map=*/false);
  EXPECT_TRUE(any.ok());
  ASSERT_TRUE(any.root().IsSequence());
  EXPECT_EQ(any.root().items[1].scalar, "2");
  EXPECT_EQ(any.root().items[1].line, 2);
}

TEST(YamlReader, TreeKeepsOrderDuplicatesAndPositions) {
  YamlReader yaml("t.yaml", "b: 1\na:\n  x: [3, 4]\nb: 2\nn:\n");
  ASSERT_TRUE(yaml.ok());
  const YamlNode& root = yaml.root();
  ASSERT_EQ(root.entries.size(), 4u);
  EXPECT_EQ(root.entries[0].first.scalar, "b");
  EXPECT_EQ(root.entries[2].first.scalar, "b");
  EXPECT_EQ(root.entries[2].second.scalar, "2");
  EXPECT_EQ(root.Find("b")->scalar, "1");  // the first one
  const YamlNode* x = root.Find("a")->Find("x");
  ASSERT_NE(x, nullptr);
  EXPECT_EQ(x->line, 3);
  EXPECT_EQ(x->column, 6);
  EXPECT_TRUE(root.Find("n")->IsNull());
  EXPECT_EQ(root.Find("missing"), nullptr);
  EXPECT_EQ(yaml.Number(*root.Find("n"), "n"), 0);
  EXPECT_EQ(yaml.errors().size(), 1u);  // "n: expected a number": present, but null
  EXPECT_NE(yaml.errors()[0].find("n: expected a number"), std::string::npos);
}

}  // namespace
}  // namespace stereobench
