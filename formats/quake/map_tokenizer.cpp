#include "gbsp/formats/quake/map_tokenizer.h"

#include "gbsp/model/diagnostics.h"

namespace gbsp::quake {

namespace {

bool isSpace(char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\n' || c == '\f' || c == '\v'; }
bool isPunctuation(char c) { return c == '{' || c == '}' || c == '(' || c == ')' || c == '[' || c == ']'; }
// Bytes that never occur in a text .map: C0 controls other than white space, and DEL.
bool isControl(char c) {
  const unsigned char u = static_cast<unsigned char>(c);
  return (u < 0x20 && !isSpace(c)) || u == 0x7f;
}

std::string hexByte(unsigned char c) {
  static constexpr char kHex[] = "0123456789abcdef";
  return std::string("0x") + kHex[c >> 4] + kHex[c & 15];
}

}  // namespace

std::string printable(std::string_view text) { return printableExcerpt(text); }

std::string describe(const Token& token) {
  switch (token.kind) {
    case TokenKind::End:
      return "the end of the file";
    case TokenKind::OpenBrace:
      return "'{'";
    case TokenKind::CloseBrace:
      return "'}'";
    case TokenKind::OpenParen:
      return "'('";
    case TokenKind::CloseParen:
      return "')'";
    case TokenKind::OpenBracket:
      return "'['";
    case TokenKind::CloseBracket:
      return "']'";
    case TokenKind::String:
      return "the string \"" + printable(token.text) + "\"";
    case TokenKind::Word:
      return "\"" + printable(token.text) + "\"";
  }
  return "?";
}

Tokenizer::Tokenizer(std::string_view text, std::string file) : text_(text), file_(std::move(file)) {
  // A UTF-8 byte order mark is not part of the text.
  if (text_.substr(0, 3) == "\xEF\xBB\xBF") position_ = 3;
}

void Tokenizer::fail(uint32_t line, uint32_t column, const std::string& message) const {
  Diagnostic diagnostic{Severity::Error, file_, line, "", message};
  diagnostic.column = column;
  throw Error(ErrorKind::BadInput, std::move(diagnostic));
}

void Tokenizer::advance() {
  if (text_[position_] == '\n') {
    ++line_;
    column_ = 1;
  } else {
    ++column_;
  }
  ++position_;
}

void Tokenizer::skipSpaceAndComments() {
  while (position_ < text_.size()) {
    const char c = text_[position_];
    if (isSpace(c)) {
      advance();
    } else if (c == '/' && position_ + 1 < text_.size() && text_[position_ + 1] == '/') {
      while (position_ < text_.size() && text_[position_] != '\n') {
        if (isControl(text_[position_]) && text_[position_] != '\t') {
          fail(line_, column_,
               "unexpected byte " + hexByte(static_cast<unsigned char>(text_[position_])) +
                   " in a comment (a .map file is text; is this binary data?)");
        }
        advance();
      }
    } else {
      return;
    }
  }
}

Token Tokenizer::lex(bool textureName) {
  skipSpaceAndComments();
  Token token;
  token.line = line_;
  token.column = column_;
  if (position_ >= text_.size()) return token;
  const char c = text_[position_];
  if (isControl(c)) {
    fail(line_, column_,
         "unexpected byte " + hexByte(static_cast<unsigned char>(c)) + " (a .map file is text; is this binary data?)");
  }
  if (c == '"') {
    advance();
    token.kind = TokenKind::String;
    while (true) {
      if (position_ >= text_.size() || text_[position_] == '\n') {
        fail(token.line, token.column, "the string that starts here is not closed on its line (expected '\"')");
      }
      char d = text_[position_];
      if (d == '"') {
        advance();
        break;
      }
      if (d == '\\' && position_ + 1 < text_.size() && (text_[position_ + 1] == '"' || text_[position_ + 1] == '\\')) {
        advance();
        d = text_[position_];
      } else if (isControl(d) && d != '\t') {
        fail(line_, column_,
             "unexpected byte " + hexByte(static_cast<unsigned char>(d)) +
                 " in a string (a .map file is text; is this binary data?)");
      }
      if (token.text.size() >= kMaxTokenLength) {
        fail(token.line, token.column, "the string is longer than " + std::to_string(kMaxTokenLength) + " bytes");
      }
      token.text += d;
      advance();
    }
    return token;
  }
  if (!textureName && isPunctuation(c)) {
    token.kind = c == '{'   ? TokenKind::OpenBrace
                 : c == '}' ? TokenKind::CloseBrace
                 : c == '(' ? TokenKind::OpenParen
                 : c == ')' ? TokenKind::CloseParen
                 : c == '[' ? TokenKind::OpenBracket
                            : TokenKind::CloseBracket;
    token.text = std::string(1, c);
    advance();
    return token;
  }
  token.kind = TokenKind::Word;
  const size_t start = position_;
  while (position_ < text_.size()) {
    const char d = text_[position_];
    if (isSpace(d) || (!textureName && (isPunctuation(d) || d == '"'))) break;
    if (!textureName && d == '/' && position_ + 1 < text_.size() && text_[position_ + 1] == '/') break;
    if (isControl(d)) {
      fail(
          line_, column_,
          "unexpected byte " + hexByte(static_cast<unsigned char>(d)) + " (a .map file is text; is this binary data?)");
    }
    if (position_ - start >= kMaxTokenLength) {
      fail(token.line, token.column, "the word is longer than " + std::to_string(kMaxTokenLength) + " bytes");
    }
    advance();
  }
  token.text = std::string(text_.substr(start, position_ - start));
  return token;
}

Token Tokenizer::next() {
  if (hasPeeked_) {
    hasPeeked_ = false;
    return std::move(peeked_);
  }
  return lex(false);
}

const Token& Tokenizer::peek() {
  if (!hasPeeked_) {
    peeked_ = lex(false);
    hasPeeked_ = true;
  }
  return peeked_;
}

Token Tokenizer::nextTextureName() {
  if (hasPeeked_) {
    // Only reachable through a misuse of the class; the peeked token is the best answer.
    hasPeeked_ = false;
    return std::move(peeked_);
  }
  return lex(true);
}

}  // namespace gbsp::quake
