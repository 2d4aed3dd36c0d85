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
