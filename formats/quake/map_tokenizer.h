// The lexical layer of Quake .map files (docs/quake-map.md): punctuation `{ } ( ) [ ]`,
// quoted strings (with \" and \\ escapes), bare words (numbers, texture names), `//`
// comments to the end of the line, LF or CRLF line ends. Every token knows its line and
// byte column (both from 1) so that errors can point at it.
#pragma once

#include <cstdint>
#include <string>
#include <string_view>

namespace gbsp::quake {

inline constexpr size_t kMaxTokenLength = 8192;  // bytes in one word or string

enum class TokenKind : uint8_t {
  End,
  OpenBrace,
  CloseBrace,
  OpenParen,
  CloseParen,
  OpenBracket,
  CloseBracket,
  String,
  Word
};

struct Token {
  TokenKind kind = TokenKind::End;
  std::string text;  // the word, or the string without its quotes and with escapes resolved
  uint32_t line = 0;
  uint32_t column = 0;
};

// "'{'", "a quoted string", "the end of the file", ... for messages.
std::string describe(const Token& token);

// The token as it can be printed in a message: at most 40 bytes, bytes outside printable
// ASCII as \xNN.
std::string printable(std::string_view text);

class Tokenizer {
 public:
  // `file` is used in errors. The text must outlive the tokenizer.
  Tokenizer(std::string_view text, std::string file);

  // The next token (punctuation stands alone: "(1" is "(" then "1"). Throws Error(BadInput)
  // at the offending byte for an unterminated string, a token longer than kMaxTokenLength
  // or a control byte (binary data).
  Token next();
  // The next token without consuming it.
  const Token& peek();
  // A texture name: everything up to the next white space (so "{fence" and "*04water" are
  // one word), or a quoted string. Must not follow a peek().
  Token nextTextureName();

  [[noreturn]] void fail(uint32_t line, uint32_t column, const std::string& message) const;
  [[noreturn]] void fail(const Token& at, const std::string& message) const { fail(at.line, at.column, message); }
  const std::string& file() const { return file_; }

 private:
  void skipSpaceAndComments();
  Token lex(bool textureName);
  void advance();  // one byte, keeping line and column

  std::string_view text_;
  std::string file_;
  size_t position_ = 0;
  uint32_t line_ = 1;
  uint32_t column_ = 1;
  bool hasPeeked_ = false;
  Token peeked_;
};

}  // namespace gbsp::quake
