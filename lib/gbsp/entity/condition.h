// Transition conditions: the small boolean language of the state transition table and its
// compiled postfix form (entity_model.h, Op).
//
//   condition := or
//   or        := and { "||" and }
//   and       := unary { "&&" unary }
//   unary     := "!" unary | primary
//   primary   := NAME | "true" | "(" or ")"
//   NAME      := [A-Za-z_][A-Za-z0-9_]*   (the game binds each name to a predicate)
//
// `&&` and `||` are left-associative; `!` binds tightest, then `&&`, then `||` (as in C++).
// Compilation is a recursive-descent parse emitting postfix code; the canonical text is
// printed back from the code with the fewest parentheses that keep the same tree, so
// compile(text(code)) == code.
#pragma once

#include <cstdint>
#include <functional>
#include <span>
#include <string>
#include <string_view>
#include <unordered_map>
#include <vector>

namespace gbsp::entity {

// Limits that keep evaluation allocation-free: at most kMaxConditionDepth values on the stack.
inline constexpr uint32_t kMaxConditionDepth = 64;
inline constexpr uint32_t kMaxConditionLength = 4096;  // instructions

struct ConditionError {
  uint32_t column = 0;  // 1-based byte column in the condition text
  std::string message;
};

// Compiles `text` to postfix `code`. Each name is looked up in `names` and appended when new
// (its index is the condition id). Returns false with `error` set on a syntax error; `code`
// and `names` are then unspecified.
bool compileCondition(std::string_view text, std::vector<std::string>& names, std::vector<uint32_t>& code,
                      ConditionError& error);
// The same with the caller's index of `names` (name -> id, kept in step by the call), so that
// the conditions of a machine with many names compile in linear time. The 4,096-instruction
// limit is checked as code is emitted: a longer condition stops there.
bool compileCondition(std::string_view text, std::vector<std::string>& names,
                      std::unordered_map<std::string, uint32_t>& nameIndex, std::vector<uint32_t>& code,
                      ConditionError& error);

// The canonical infix text of valid `code` over condition names `names`.
std::string conditionText(std::span<const uint32_t> code, std::span<const std::string> names);

// Checks untrusted `code`: known opcodes, operands below `conditionCount`, no stack underflow,
// depth within kMaxConditionDepth, exactly one value left. Returns an empty string when valid,
// otherwise what is wrong.
std::string checkConditionCode(std::span<const uint32_t> code, uint32_t conditionCount);

// Evaluates valid `code`; `value(id)` gives condition `id`'s truth. Every condition named in
// the code is evaluated once per occurrence, left to right (no short-circuit), so bound
// predicates must not have side effects.
bool evaluateCondition(std::span<const uint32_t> code, const std::function<bool(uint32_t)>& value);

}  // namespace gbsp::entity
