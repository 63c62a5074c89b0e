// Transition conditions: parse, canonical text, errors with columns, evaluation, code checks.
#include <gtest/gtest.h>

#include "gbsp/entity/condition.h"
#include "gbsp/entity/entity_model.h"

using namespace gbsp::entity;

namespace {

std::vector<uint32_t> compileOk(const std::string& text, std::vector<std::string>& names) {
  std::vector<uint32_t> code;
  ConditionError error;
  EXPECT_TRUE(compileCondition(text, names, code, error)) << text << ": " << error.message;
  return code;
}

ConditionError compileFails(const std::string& text) {
  std::vector<std::string> names;
  std::vector<uint32_t> code;
  ConditionError error;
  EXPECT_FALSE(compileCondition(text, names, code, error)) << text;
  return error;
}

bool eval(const std::string& text, std::initializer_list<std::pair<const char*, bool>> values) {
  std::vector<std::string> names;
  const std::vector<uint32_t> code = compileOk(text, names);
  return evaluateCondition(code, [&](uint32_t id) {
    for (const auto& [name, value] : values)
      if (names[id] == name) return value;
    ADD_FAILURE() << "unexpected condition " << names[id];
    return false;
  });
}

}  // namespace

TEST(compileCondition, emitsPostfixWithNotBindingTighterThanAndThanOr) {
  std::vector<std::string> names;
  const std::vector<uint32_t> code = compileOk("isThreatened && !StrongerThanEnemy || isSafe", names);
  ASSERT_EQ(names, (std::vector<std::string>{"isThreatened", "StrongerThanEnemy", "isSafe"}));
  const std::vector<uint32_t> expected = {instruction(Op::Condition, 0), instruction(Op::Condition, 1),
                                          instruction(Op::Not),          instruction(Op::And),
                                          instruction(Op::Condition, 2), instruction(Op::Or)};
  EXPECT_EQ(code, expected);
}

TEST(compileCondition, reusesIdsOfRepeatedNames) {
  std::vector<std::string> names{"a"};
  const std::vector<uint32_t> code = compileOk("b || a && b", names);
  EXPECT_EQ(names, (std::vector<std::string>{"a", "b"}));
  EXPECT_EQ(code.front(), instruction(Op::Condition, 1));
}

TEST(conditionText, printsFewestParenthesesAndRecompilesToTheSameCode) {
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"a && b && c", "a && b && c"},
      {"a && (b && c)", "a && (b && c)"},
      {"(a || b) && !c", "(a || b) && !c"},
      {"((a)) || (b && c)", "a || b && c"},
      {"!(a && b)", "!(a && b)"},
      {"!!a", "!!a"},
      {"  true  ", "true"},
      {"!(a || b) || !c && d", "!(a || b) || !c && d"},
  };
  for (const auto& [input, canonical] : cases) {
    std::vector<std::string> names;
    const std::vector<uint32_t> code = compileOk(input, names);
    EXPECT_EQ(conditionText(code, names), canonical) << input;
    std::vector<std::string> names2 = names;
    EXPECT_EQ(compileOk(conditionText(code, names), names2), code) << input;
  }
}

TEST(compileCondition, reportsTheColumnOfSyntaxErrors) {
  EXPECT_EQ(compileFails("a && ").column, 6u);
  EXPECT_EQ(compileFails("a & b").column, 3u);
  EXPECT_NE(compileFails("a & b").message.find("'&&'"), std::string::npos);
  EXPECT_EQ(compileFails("(a || b").column, 8u);
  EXPECT_NE(compileFails("(a || b").message.find("column 1"), std::string::npos);
  EXPECT_EQ(compileFails("a b").column, 3u);
  EXPECT_EQ(compileFails("a + b").column, 3u);
  EXPECT_EQ(compileFails("").column, 1u);
  EXPECT_EQ(compileFails("a && )").column, 6u);
  EXPECT_EQ(compileFails(std::string(70, '!') + "a").column, 65u);
}

TEST(compileCondition, stopsAtTheInstructionLimitWhileParsing) {
  std::string text = "n0";
  for (int i = 1; i < 100000; ++i) text += " || n" + std::to_string(i);
  std::vector<std::string> names;
  std::vector<uint32_t> code;
  ConditionError error;
  EXPECT_FALSE(compileCondition(text, names, code, error));
  EXPECT_NE(error.message.find("more than 4096 operations"), std::string::npos) << error.message;
  EXPECT_LE(names.size(), size_t(kMaxConditionLength));  // stopped early: not all 100,000 names
  EXPECT_GT(error.column, 1u);
}

TEST(compileCondition, sharesTheCallersNameIndex) {
  std::vector<std::string> names;
  std::unordered_map<std::string, uint32_t> index;
  std::vector<uint32_t> first, second;
  ConditionError error;
  ASSERT_TRUE(compileCondition("a && b", names, index, first, error));
  ASSERT_TRUE(compileCondition("b || c", names, index, second, error));
  EXPECT_EQ(names, (std::vector<std::string>{"a", "b", "c"}));
  EXPECT_EQ(index.at("c"), 2u);
}

TEST(evaluateCondition, followsTheTruthTables) {
  for (bool a : {false, true}) {
    for (bool b : {false, true}) {
      EXPECT_EQ(eval("a && b", {{"a", a}, {"b", b}}), a && b);
      EXPECT_EQ(eval("a || b", {{"a", a}, {"b", b}}), a || b);
      EXPECT_EQ(eval("!a && b", {{"a", a}, {"b", b}}), !a && b);
      EXPECT_EQ(eval("!(a && b)", {{"a", a}, {"b", b}}), !(a && b));
      EXPECT_EQ(eval("a && !b || !a && b", {{"a", a}, {"b", b}}), a != b);
    }
  }
  EXPECT_TRUE(eval("true", {}));
  EXPECT_FALSE(eval("!true", {}));
}

TEST(checkConditionCode, rejectsMalformedCode) {
  EXPECT_EQ(checkConditionCode(std::vector<uint32_t>{instruction(Op::Condition, 0)}, 1), "");
  EXPECT_NE(checkConditionCode(std::vector<uint32_t>{}, 1), "");
  EXPECT_NE(checkConditionCode(std::vector<uint32_t>{instruction(Op::Condition, 1)}, 1), "");
  EXPECT_NE(checkConditionCode(std::vector<uint32_t>{instruction(Op::Not)}, 1), "");
  EXPECT_NE(checkConditionCode(std::vector<uint32_t>{instruction(Op::True), instruction(Op::And)}, 1), "");
  EXPECT_NE(checkConditionCode(std::vector<uint32_t>{instruction(Op::True), instruction(Op::True)}, 1), "");
  EXPECT_NE(checkConditionCode(std::vector<uint32_t>{99}, 1), "");
  std::vector<uint32_t> deep(65, instruction(Op::True));
  EXPECT_NE(checkConditionCode(deep, 1), "");
}
