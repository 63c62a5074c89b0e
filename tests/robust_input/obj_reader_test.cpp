// The OBJ reader's diagnostics: errors carry the file and the line, and say what was found.
#include <gtest/gtest.h>

#include "gbsp/formats/obj/obj_reader.h"

namespace gbsp {
namespace {

Diagnostic parseError(const std::string& text) {
  Diagnostics diagnostics;
  try {
    parseObj(text, "room.obj", diagnostics);
  } catch (const Error& error) {
    EXPECT_EQ(error.kind(), ErrorKind::BadInput);
    return error.diagnostic();
  }
  ADD_FAILURE() << "no error for:\n" << text;
  return {};
}

TEST(objReader, nonFiniteCoordinatesAreErrorsAtTheirLine) {
  for (const char* value : {"nan", "NaN", "inf", "-inf", "infinity"}) {
    SCOPED_TRACE(value);
    const Diagnostic d = parseError(std::string("o a\nv 0 0 0\nv 1 ") + value + " 0\n");
    EXPECT_EQ(d.file, "room.obj");
    EXPECT_EQ(d.line, 3u);
    EXPECT_NE(d.message.find("not a finite number"), std::string::npos) << d.message;
  }
}

TEST(objReader, numbersBeyondDoubleAreOutOfRange) {
  const Diagnostic d = parseError("v 0 -1e400 0\n");
  EXPECT_EQ(d.line, 1u);
  EXPECT_NE(d.message.find("out of range"), std::string::npos) << d.message;
}

TEST(objReader, doubleSignIsNotANumber) {
  EXPECT_NE(parseError("v +-1 0 0\n").message.find("expected a number"), std::string::npos);
  EXPECT_NE(parseError("v ++1 0 0\n").message.find("expected a number"), std::string::npos);
}

TEST(objReader, emptyAndBlankFilesAreErrors) {
  EXPECT_NE(parseError("").message.find("the file is empty"), std::string::npos);
  EXPECT_NE(parseError(" \r\n\t\n").message.find("only white space"), std::string::npos);
}

TEST(objReader, unprintableBytesAreEscapedInMessages) {
  Diagnostics diagnostics;
  parseObj(std::string("\x01\xff junk\nv 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n"), "room.obj", diagnostics);
  ASSERT_EQ(diagnostics.list().size(), 1u);
  EXPECT_EQ(diagnostics.list()[0].line, 1u);
  EXPECT_NE(diagnostics.list()[0].message.find("'\\x01\\xff'"), std::string::npos) << diagnostics.list()[0].message;
}

TEST(objReader, indexOutOfRangeSaysHowManyAreDefined) {
  const Diagnostic d = parseError("v 0 0 0\nv 1 0 0\nf 1 2 3\n");
  EXPECT_EQ(d.line, 3u);
  EXPECT_NE(d.message.find("vertex index 3 is out of range (2 defined so far"), std::string::npos) << d.message;
}

}  // namespace
}  // namespace gbsp
