// --holdout's text (pipeline::ParseHoldout): windows t0:len in GPS seconds of week, or auto.
#include <gtest/gtest.h>

#include <string>

#include "memsgins/error.h"
#include "memsgins/pipeline/job.h"

namespace memsgins::pipeline {
namespace {

TEST(ParseHoldout, WindowsAndAuto) {
  const HoldoutRequest r = ParseHoldout("408700:15, 408800.5:30,1e5:0.25");
  EXPECT_FALSE(r.automatic);
  ASSERT_EQ(r.windows.size(), 3u);
  EXPECT_DOUBLE_EQ(r.windows[0].start_s, 408700.0);
  EXPECT_DOUBLE_EQ(r.windows[0].end_s, 408715.0);
  EXPECT_DOUBLE_EQ(r.windows[1].start_s, 408800.5);
  EXPECT_DOUBLE_EQ(r.windows[1].end_s, 408830.5);
  EXPECT_DOUBLE_EQ(r.windows[2].end_s, 100000.25);
  EXPECT_TRUE(r.Any());
  const HoldoutRequest a = ParseHoldout("auto");
  EXPECT_TRUE(a.automatic);
  EXPECT_TRUE(a.windows.empty());
  EXPECT_FALSE(HoldoutRequest{}.Any());
}

TEST(ParseHoldout, BadTextNamesTheFlag) {
  for (const std::string bad : {"", "408700", "408700:", ":15", "1:2:3", "a:1", "1:nan",
                                "1:inf", "408700:15,,408800:15", "AUTO"}) {
    try {
      ParseHoldout(bad);
      ADD_FAILURE() << "accepted '" << bad << "'";
    } catch (const Error& e) {
      EXPECT_EQ(std::string(e.what()).rfind("--holdout: ", 0), 0u) << e.what();
      EXPECT_NE(std::string(e.what()).find("expected"), std::string::npos) << e.what();
    }
  }
  for (const std::string bad : {"408700:0", "408700:-1"}) {
    EXPECT_THROW(ParseHoldout(bad), Error) << bad;
  }
}

}  // namespace
}  // namespace memsgins::pipeline
