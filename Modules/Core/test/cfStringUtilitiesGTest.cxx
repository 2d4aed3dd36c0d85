#include "cfStringUtilities.h"

#include <gtest/gtest.h>

TEST(StringUtilities, LowerCaseEndingsAndTrimming)
{
  EXPECT_EQ(cf::ToLower("Head.NII.GZ"), "head.nii.gz");
  EXPECT_TRUE(cf::EndsWith(cf::ToLower("Head.NII.GZ"), ".nii.gz"));
  EXPECT_FALSE(cf::EndsWith("a.nii", ".nii.gz"));
  EXPECT_FALSE(cf::EndsWith("", ".vtk"));
  EXPECT_TRUE(cf::EndsWith(".vtk", ".vtk"));
  EXPECT_EQ(cf::Trim(" \t nasion \r\n"), "nasion");
  EXPECT_EQ(cf::Trim(" \t\r\n"), "");
  EXPECT_EQ(cf::Trim("a b"), "a b");
}

TEST(StringUtilities, InputBytesInMessagesAreOneLineAndBounded)
{
  EXPECT_EQ(cf::QuoteInputBytes("1.5e"), "1.5e");
  EXPECT_EQ(cf::QuoteInputBytes(std::string("1\n2\0", 4)), "1\\x0a2\\x00");
  EXPECT_EQ(cf::QuoteInputBytes("\xff"), "\\xff");
  const std::string quoted = cf::QuoteInputBytes(std::string(1000, 'a'), 10);
  EXPECT_EQ(quoted, "aaaaaaaaaa...");
}
