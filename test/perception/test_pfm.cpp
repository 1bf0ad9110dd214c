// PFM reading: the format's row order and byte order, AirSim's row order on
// the real files, and malformed files.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <string>

#include "test_support.hpp"
#include "unik_search/perception/error.hpp"
#include "unik_search/perception/pfm.hpp"

namespace unik::perception {
namespace {

std::string tempPath(const std::string& name) {
  return ::testing::TempDir() + "/unik_pfm_" + name;
}

void writeBytes(const std::string& path, const std::string& header, const void* data, size_t bytes) {
  std::ofstream out(path, std::ios::binary);
  out << header;
  out.write(static_cast<const char*>(data), static_cast<std::streamsize>(bytes));
}

uint32_t bigEndianBits(float v) {
  uint32_t u = 0;
  std::memcpy(&u, &v, 4);
  return (u >> 24) | ((u >> 8) & 0xff00u) | ((u << 8) & 0xff0000u) | (u << 24);
}

template <typename F>
std::string errorOf(F&& f) {
  try {
    f();
  } catch (const PerceptionError& e) {
    return e.what();
  }
  return "no error";
}

TEST(Pfm, StandardFileStoresTheBottomRowFirst) {
  // 2 columns x 3 rows; the file's first row is the image's bottom row.
  const float stored[6] = {5, 6, 3, 4, 1, 2};
  const std::string path = tempPath("standard.pfm");
  writeBytes(path, "Pf\n2 3\n-1.0\n", stored, sizeof(stored));
  const cv::Mat image = readPfm(path, PfmRowOrder::kBottomToTop);
  ASSERT_EQ(image.type(), CV_32FC1);
  ASSERT_EQ(image.size(), cv::Size(2, 3));
  EXPECT_EQ(image.at<float>(0, 0), 1.0f);  // top-left
  EXPECT_EQ(image.at<float>(0, 1), 2.0f);
  EXPECT_EQ(image.at<float>(2, 0), 5.0f);  // bottom-left
  const cv::Mat top_first = readPfm(path, PfmRowOrder::kTopToBottom);
  EXPECT_EQ(top_first.at<float>(0, 0), 5.0f);
}

TEST(Pfm, PositiveScaleMeansBigEndian) {
  const uint32_t stored[2] = {bigEndianBits(1.5f), bigEndianBits(-65504.0f)};
  const std::string path = tempPath("big.pfm");
  writeBytes(path, "Pf\n2 1\n1.000000\n", stored, sizeof(stored));
  const cv::Mat image = readPfm(path, PfmRowOrder::kBottomToTop);
  EXPECT_EQ(image.at<float>(0, 0), 1.5f);
  EXPECT_EQ(image.at<float>(0, 1), -65504.0f);
}

TEST(Pfm, ColourFileKeepsThreeChannels) {
  const float stored[6] = {1, 2, 3, 4, 5, 6};
  const std::string path = tempPath("colour.pfm");
  writeBytes(path, "PF\n2 1\n-1\n", stored, sizeof(stored));
  const cv::Mat image = readPfm(path, PfmRowOrder::kBottomToTop);
  ASSERT_EQ(image.type(), CV_32FC3);
  EXPECT_EQ(image.at<cv::Vec3f>(0, 1)[2], 6.0f);
}

TEST(Pfm, WriteReadRoundTripInBothOrders) {
  cv::Mat image(4, 3, CV_32FC1);
  for (int i = 0; i < 12; ++i) image.at<float>(i / 3, i % 3) = 0.25f * i;
  image.at<float>(1, 1) = std::numeric_limits<float>::quiet_NaN();
  for (PfmRowOrder order : {PfmRowOrder::kBottomToTop, PfmRowOrder::kTopToBottom}) {
    const std::string path = tempPath(std::string("round_") + toString(order) + ".pfm");
    writePfm(path, image, order);
    const cv::Mat back = readPfm(path, order);
    ASSERT_EQ(back.size(), image.size());
    for (int i = 0; i < 12; ++i) {
      const float a = image.at<float>(i / 3, i % 3), b = back.at<float>(i / 3, i % 3);
      if (std::isnan(a)) {
        EXPECT_TRUE(std::isnan(b));
      } else {
        EXPECT_EQ(a, b) << "pixel " << i << " order " << toString(order);
      }
    }
  }
}

TEST(Pfm, MalformedFilesGiveClearErrors) {
  const float two[2] = {1, 2};
  struct Case {
    std::string name, header;
    size_t bytes;
    std::string expected;
  };
  const Case cases[] = {
      {"magic.pfm", "P6\n2 1\n-1\n", 8, "not a PFM file"},
      {"size.pfm", "Pf\n2 x\n-1\n", 8, "malformed PFM header"},
      {"zero.pfm", "Pf\n0 1\n-1\n", 8, "outside"},
      {"scale.pfm", "Pf\n2 1\n0\n", 8, "non-zero"},
      {"short.pfm", "Pf\n2 2\n-1\n", 8, "truncated"},
      {"long.pfm", "Pf\n1 1\n-1\n", 8, "more data"},
      {"header.pfm", "Pf\n2", 0, "truncated PFM header"},
  };
  for (const Case& c : cases) {
    const std::string path = tempPath(c.name);
    writeBytes(path, c.header, two, c.bytes);
    const std::string error = errorOf([&] { readPfm(path, PfmRowOrder::kBottomToTop); });
    EXPECT_NE(error.find(c.expected), std::string::npos) << c.name << ": " << error;
    EXPECT_NE(error.find(path), std::string::npos) << "message names the file: " << error;
  }
  EXPECT_NE(errorOf([] { readPfm("/nonexistent/depth.pfm", PfmRowOrder::kTopToBottom); }).find("cannot open"),
            std::string::npos);
}

TEST(Pfm, ParsesRowOrderNames) {
  PfmRowOrder order = PfmRowOrder::kBottomToTop;
  EXPECT_TRUE(parsePfmRowOrder("airsim", &order));
  EXPECT_EQ(order, PfmRowOrder::kTopToBottom);
  EXPECT_TRUE(parsePfmRowOrder("standard", &order));
  EXPECT_EQ(order, PfmRowOrder::kBottomToTop);
  EXPECT_FALSE(parsePfmRowOrder("upside-down", &order));
}

// The UE4/AirSim files are written top row first (AirSim's write_pfm does not
// flip): read that way, the sky (no return, 65504) is at the top of 0_0 as in
// its PNG and the ground 3-4 m in front of the camera at the bottom; read in
// the standard order the view would be upside down.
TEST(PfmUe4, AirSimFilesStoreTheTopRowFirst) {
  UNIK_REQUIRE_UE4_DATA();
  const cv::Mat depth = readPfm(test::ue4File("0_0.pfm"), PfmRowOrder::kTopToBottom);
  ASSERT_EQ(depth.size(), cv::Size(1280, 720));
  EXPECT_EQ(depth.at<float>(0, 640), 65504.0f);
  EXPECT_EQ(depth.at<float>(5, 10), 65504.0f);
  EXPECT_NEAR(depth.at<float>(719, 640), 3.14f, 0.05f);  // the grass at the bottom edge
  // Planar depth (AirSim DepthPlanar): flat ground has one depth per row.
  const cv::Mat flat = readPfm(test::ue4File("5_0.pfm"), PfmRowOrder::kTopToBottom);
  EXPECT_NEAR(flat.at<float>(719, 0), flat.at<float>(719, 1279), 0.01f);
  const cv::Mat flipped = readPfm(test::ue4File("0_0.pfm"), PfmRowOrder::kBottomToTop);
  EXPECT_EQ(flipped.at<float>(719, 640), 65504.0f);
}

}  // namespace
}  // namespace unik::perception
