#pragma once
// Portable Float Map (PFM) depth files.
//
// The format stores rows bottom-to-top (the first row in the file is the
// image's last) and the sign of the scale line gives the byte order
// (negative: little-endian). AirSim's writers (airsim.write_pfm in Python and
// writePFMfile in C++) ignore the row order and write the top row first, so a
// reader has to be told which convention a file follows.
#include <string>

#include <opencv2/core.hpp>

namespace unik::perception {

enum class PfmRowOrder {
  kBottomToTop,  // the PFM specification
  kTopToBottom,  // AirSim's PFM files (the ../shared/data/ue4_airsim set)
};

// Parses "standard" / "bottom-to-top" or "airsim" / "top-to-bottom".
bool parsePfmRowOrder(const std::string& text, PfmRowOrder* order);
const char* toString(PfmRowOrder order);

// Reads a PFM file into a CV_32FC1 ("Pf") or CV_32FC3 ("PF", RGB order)
// matrix with row 0 the image's top row, values as stored (no scaling).
// Throws PerceptionError naming the file and what is wrong with it.
cv::Mat readPfm(const std::string& path, PfmRowOrder order);

// Writes a CV_32FC1 or CV_32FC3 matrix (row 0 = top) little-endian in the
// given row order. Throws PerceptionError when the file cannot be written.
void writePfm(const std::string& path, const cv::Mat& image, PfmRowOrder order);

}  // namespace unik::perception
