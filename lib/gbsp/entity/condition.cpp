// Recursive-descent compiler, checker, printer and evaluator of transition conditions.
#include "gbsp/entity/condition.h"

#include <cctype>

#include "gbsp/entity/entity_model.h"

namespace gbsp::entity {
namespace {

bool isNameStart(char c) { return std::isalpha(static_cast<unsigned char>(c)) || c == '_'; }
bool isNameChar(char c) { return std::isalnum(static_cast<unsigned char>(c)) || c == '_'; }

enum class Token { Name, True, Not, And, Or, Open, Close, End };

class ConditionParser {
 public:
  ConditionParser(std::string_view text, std::vector<std::string>& names,
                  std::unordered_map<std::string, uint32_t>& index, std::vector<uint32_t>& code)
      : text_(text), names_(names), index_(index), code_(code) {}

  bool run(ConditionError& error) {
    code_.clear();
    if (!next()) return fail(error);
    if (token_ == Token::End) {
      error_ = {1, "the condition is empty (write \"true\" for a row that always fires)"};
      return fail(error);
    }
    if (!parseOr(0)) return fail(error);
    if (token_ != Token::End) {
      error_ = {tokenColumn_, "unexpected " + describe() + " after a complete condition"};
      return fail(error);
    }
    if (code_.size() > kMaxConditionLength) {
      error_ = {1, "the condition has " + std::to_string(code_.size()) + " operations (the limit is " +
                       std::to_string(kMaxConditionLength) + ")"};
      return fail(error);
    }
    return true;
  }

 private:
  bool fail(ConditionError& error) {
    error = error_;
    return false;
  }

  std::string describe() const {
    switch (token_) {
      case Token::Name:
        return "name '" + std::string(tokenText_) + "'";
      case Token::True:
        return "'true'";
      case Token::Not:
        return "'!'";
      case Token::And:
        return "'&&'";
      case Token::Or:
        return "'||'";
      case Token::Open:
        return "'('";
      case Token::Close:
        return "')'";
      case Token::End:
        return "the end of the condition";
    }
    return "?";
  }

  // Reads the next token into token_/tokenText_/tokenColumn_.
  bool next() {
    while (position_ < text_.size() && std::isspace(static_cast<unsigned char>(text_[position_]))) ++position_;
    tokenColumn_ = static_cast<uint32_t>(position_ + 1);
    if (position_ >= text_.size()) {
      token_ = Token::End;
      return true;
    }
    const char c = text_[position_];
    const auto two = [&](char second) { return position_ + 1 < text_.size() && text_[position_ + 1] == second; };
    if (isNameStart(c)) {
      const size_t start = position_;
      while (position_ < text_.size() && isNameChar(text_[position_])) ++position_;
      tokenText_ = text_.substr(start, position_ - start);
      token_ = tokenText_ == "true" ? Token::True : Token::Name;
      return true;
    }
    if (c == '!') {
      token_ = Token::Not;
      ++position_;
      return true;
    }
    if (c == '(' || c == ')') {
      token_ = c == '(' ? Token::Open : Token::Close;
      ++position_;
      return true;
    }
    if (c == '&' || c == '|') {
      if (!two(c)) {
        error_ = {tokenColumn_, std::string("'") + c + "' is not an operator (write '" + c + c + "')"};
        return false;
      }
      token_ = c == '&' ? Token::And : Token::Or;
      position_ += 2;
      return true;
    }
    error_ = {tokenColumn_,
              std::string("unexpected character '") + c + "' (conditions use names, !, &&, || and parentheses)"};
    return false;
  }

  // Appends one instruction; a condition longer than the limit stops here, at the token
  // that makes it too long, instead of being parsed to its end first.
  // The evaluation stack's depth is tracked too: an operand pushes a value, && and || pop one.
  // A condition needing more than kMaxConditionDepth values at once (a && (b && (c && ...)))
  // does not fit the evaluator's stack and stops at that operand.
  bool emit(uint32_t word) {
    if (code_.size() >= kMaxConditionLength) {
      error_ = {tokenColumn_,
                "the condition has more than " + std::to_string(kMaxConditionLength) + " operations (the limit)"};
      return false;
    }
    const Op op = opcodeOf(word);
    if (op == Op::Condition || op == Op::True) {
      if (++stackDepth_ > kMaxConditionDepth) {
        error_ = {tokenColumn_, "the condition keeps more than " + std::to_string(kMaxConditionDepth) +
                                    " operands pending at once (the evaluation stack's limit); group it differently"};
        return false;
      }
    } else if (op == Op::And || op == Op::Or) {
      --stackDepth_;
    }
    code_.push_back(word);
    return true;
  }

  bool parseOr(uint32_t depth) {
    if (!parseAnd(depth)) return false;
    while (token_ == Token::Or) {
      if (!next() || !parseAnd(depth)) return false;
      if (!emit(instruction(Op::Or))) return false;
    }
    return true;
  }

  bool parseAnd(uint32_t depth) {
    if (!parseUnary(depth)) return false;
    while (token_ == Token::And) {
      if (!next() || !parseUnary(depth)) return false;
      if (!emit(instruction(Op::And))) return false;
    }
    return true;
  }

  // A '!' or '(' opens nesting level `level`: 64 levels are allowed, the token that would open
  // the 65th is an error.
  bool checkNesting(uint32_t level) {
    if (level <= kMaxConditionDepth) return true;
    error_ = {tokenColumn_, "the condition nests deeper than " + std::to_string(kMaxConditionDepth) + " levels"};
    return false;
  }

  bool parseUnary(uint32_t depth) {
    if (token_ == Token::Not) {
      if (!checkNesting(depth + 1)) return false;
      if (!next() || !parseUnary(depth + 1)) return false;
      return emit(instruction(Op::Not));
    }
    return parsePrimary(depth);
  }

  bool parsePrimary(uint32_t depth) {
    switch (token_) {
      case Token::Name: {
        uint32_t id = static_cast<uint32_t>(names_.size());
        if (const auto found = index_.find(std::string(tokenText_)); found != index_.end()) {
          id = found->second;
        } else {
          if (id > kMaxConditionOperand) {
            error_ = {tokenColumn_, "too many distinct condition names"};
            return false;
          }
          names_.emplace_back(tokenText_);
          index_.emplace(names_.back(), id);
        }
        return emit(instruction(Op::Condition, id)) && next();
      }
      case Token::True:
        return emit(instruction(Op::True)) && next();
      case Token::Open: {
        if (!checkNesting(depth + 1)) return false;
        const uint32_t openColumn = tokenColumn_;
        if (!next() || !parseOr(depth + 1)) return false;
        if (token_ != Token::Close) {
          error_ = {tokenColumn_,
                    "expected ')' to close the '(' at column " + std::to_string(openColumn) + ", found " + describe()};
          return false;
        }
        return next();
      }
      default:
        error_ = {tokenColumn_, "expected a condition name, 'true', '!' or '(', found " + describe()};
        return false;
    }
  }

  std::string_view text_;
  std::vector<std::string>& names_;
  std::unordered_map<std::string, uint32_t>& index_;
  std::vector<uint32_t>& code_;
  size_t position_ = 0;
  Token token_ = Token::End;
  std::string_view tokenText_;
  uint32_t tokenColumn_ = 1;
  uint32_t stackDepth_ = 0;  // values the code emitted so far leaves on the evaluation stack
  ConditionError error_;
};

// Precedence of the node a postfix instruction builds: || 1, && 2, ! 3, operands 4.
int precedence(Op op) {
  switch (op) {
    case Op::Or:
      return 1;
    case Op::And:
      return 2;
    case Op::Not:
      return 3;
    default:
      return 4;
  }
}

}  // namespace

bool compileCondition(std::string_view text, std::vector<std::string>& names,
                      std::unordered_map<std::string, uint32_t>& nameIndex, std::vector<uint32_t>& code,
                      ConditionError& error) {
  return ConditionParser(text, names, nameIndex, code).run(error);
}

bool compileCondition(std::string_view text, std::vector<std::string>& names, std::vector<uint32_t>& code,
                      ConditionError& error) {
  std::unordered_map<std::string, uint32_t> index;
  for (uint32_t i = 0; i < names.size(); ++i) index.try_emplace(names[i], i);
  return ConditionParser(text, names, index, code).run(error);
}

std::string conditionText(std::span<const uint32_t> code, std::span<const std::string> names) {
  struct Item {
    std::string text;
    int precedence;
  };
  std::vector<Item> stack;
  for (uint32_t word : code) {
    const Op op = opcodeOf(word);
    switch (op) {
      case Op::Condition:
        stack.push_back({names[operandOf(word)], 4});
        break;
      case Op::True:
        stack.push_back({"true", 4});
        break;
      case Op::Not: {
        Item a = std::move(stack.back());
        stack.back() = {"!" + (a.precedence < 3 ? "(" + a.text + ")" : a.text), 3};
        break;
      }
      case Op::And:
      case Op::Or: {
        const int p = precedence(op);
        Item b = std::move(stack.back());
        stack.pop_back();
        Item a = std::move(stack.back());
        // Left operands of the same precedence need no parentheses (left-associative);
        // right operands do, or re-parsing would build a different tree.
        const std::string left = a.precedence < p ? "(" + a.text + ")" : a.text;
        const std::string right = b.precedence <= p ? "(" + b.text + ")" : b.text;
        stack.back() = {left + (op == Op::And ? " && " : " || ") + right, p};
        break;
      }
    }
  }
  return stack.empty() ? std::string() : stack.back().text;
}

std::string checkConditionCode(std::span<const uint32_t> code, uint32_t conditionCount) {
  if (code.empty()) return "empty condition code";
  if (code.size() > kMaxConditionLength) return "condition code longer than " + std::to_string(kMaxConditionLength);
  uint32_t depth = 0;
  for (size_t i = 0; i < code.size(); ++i) {
    const uint32_t word = code[i];
    const std::string at = "instruction " + std::to_string(i);
    switch (opcodeOf(word)) {
      case Op::Condition:
        if (operandOf(word) >= conditionCount) {
          return at + ": condition id " + std::to_string(operandOf(word)) + " out of range (" +
                 std::to_string(conditionCount) + " conditions)";
        }
        [[fallthrough]];
      case Op::True:
        if (opcodeOf(word) == Op::True && operandOf(word) != 0) return at + ": 'true' with an operand";
        if (++depth > kMaxConditionDepth) return at + ": stack deeper than " + std::to_string(kMaxConditionDepth);
        break;
      case Op::Not:
        if (operandOf(word) != 0) return at + ": '!' with an operand";
        if (depth < 1) return at + ": '!' on an empty stack";
        break;
      case Op::And:
      case Op::Or:
        if (operandOf(word) != 0) return at + ": binary operator with an operand";
        if (depth < 2) return at + ": binary operator needs two values";
        --depth;
        break;
      default:
        return at + ": unknown opcode " + std::to_string(word & 0xFFu);
    }
  }
  if (depth != 1) return "condition code leaves " + std::to_string(depth) + " values (needs exactly 1)";
  return {};
}

bool evaluateCondition(std::span<const uint32_t> code, const std::function<bool(uint32_t)>& value) {
  // A stack of bits: bit 0 is the top. Depth is at most kMaxConditionDepth == 64.
  uint64_t stack = 0;
  for (uint32_t word : code) {
    switch (opcodeOf(word)) {
      case Op::Condition:
        stack = (stack << 1) | (value(operandOf(word)) ? 1u : 0u);
        break;
      case Op::True:
        stack = (stack << 1) | 1u;
        break;
      case Op::Not:
        stack ^= 1u;
        break;
      case Op::And: {
        const uint64_t b = stack & 1u;
        stack >>= 1;
        stack = (stack & ~uint64_t{1}) | ((stack & 1u) & b);
        break;
      }
      case Op::Or: {
        const uint64_t b = stack & 1u;
        stack >>= 1;
        stack = (stack & ~uint64_t{1}) | ((stack & 1u) | b);
        break;
      }
    }
  }
  return (stack & 1u) != 0;
}

}  // namespace gbsp::entity
