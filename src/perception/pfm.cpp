#include "unik_search/perception/pfm.hpp"

#include <cmath>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <sstream>
#include <vector>

#include "unik_search/perception/error.hpp"

namespace unik::perception {
namespace {

// Reads one whitespace-delimited header token; PFM headers are ASCII.
bool readToken(std::istream& in, std::string* token) {
  token->clear();
  int c = in.get();
  while (c != EOF && std::isspace(c)) c = in.get();
  while (c != EOF && !std::isspace(c)) {
    token->push_back(static_cast<char>(c));
    if (token->size() > 64) return false;
    c = in.get();
  }
  // Exactly one whitespace character ends the last header token.
  return !token->empty() && c != EOF;
}

bool hostIsLittleEndian() {
  const uint16_t probe = 1;
  unsigned char first = 0;
  std::memcpy(&first, &probe, 1);
  return first == 1;
}

uint32_t byteSwap(uint32_t v) {
  return (v >> 24) | ((v >> 8) & 0xff00u) | ((v << 8) & 0xff0000u) | (v << 24);
}

}  // namespace

bool parsePfmRowOrder(const std::string& text, PfmRowOrder* order) {
  if (text == "standard" || text == "bottom-to-top") {
    *order = PfmRowOrder::kBottomToTop;
    return true;
  }
  if (text == "airsim" || text == "top-to-bottom") {
    *order = PfmRowOrder::kTopToBottom;
    return true;
  }
  return false;
}

const char* toString(PfmRowOrder order) {
  return order == PfmRowOrder::kBottomToTop ? "bottom-to-top" : "top-to-bottom";
}

cv::Mat readPfm(const std::string& path, PfmRowOrder order) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw PerceptionError("cannot open PFM depth file '" + path + "'");
  std::string magic, width_text, height_text, scale_text;
  if (!readToken(in, &magic) || (magic != "Pf" && magic != "PF")) {
    throw PerceptionError("'" + path + "' is not a PFM file (expected 'Pf' or 'PF' header, got '" +
                          magic.substr(0, 16) + "')");
  }
  if (!readToken(in, &width_text) || !readToken(in, &height_text) ||
      !readToken(in, &scale_text)) {
    throw PerceptionError("'" + path + "': truncated PFM header");
  }
  long width = 0, height = 0;
  double scale = 0.0;
  try {
    size_t used_w = 0, used_h = 0, used_s = 0;
    width = std::stol(width_text, &used_w);
    height = std::stol(height_text, &used_h);
    scale = std::stod(scale_text, &used_s);
    if (used_w != width_text.size() || used_h != height_text.size() ||
        used_s != scale_text.size()) {
      throw std::invalid_argument("trailing characters");
    }
  } catch (const std::exception&) {
    throw PerceptionError("'" + path + "': malformed PFM header (size '" + width_text + " " +
                          height_text + "', scale '" + scale_text + "')");
  }
  constexpr long kMaxSide = 1 << 15;
  if (width < 1 || height < 1 || width > kMaxSide || height > kMaxSide) {
    throw PerceptionError("'" + path + "': PFM size " + width_text + "x" + height_text +
                          " outside 1.." + std::to_string(kMaxSide));
  }
  if (!std::isfinite(scale) || scale == 0.0) {
    throw PerceptionError("'" + path + "': PFM scale must be a non-zero number, got '" +
                          scale_text + "'");
  }
  const int channels = magic == "PF" ? 3 : 1;
  const bool file_little_endian = scale < 0.0;
  const size_t row_floats = static_cast<size_t>(width) * channels;
  cv::Mat image(static_cast<int>(height), static_cast<int>(width), CV_32FC(channels));
  for (long r = 0; r < height; ++r) {
    const int row = order == PfmRowOrder::kBottomToTop ? static_cast<int>(height - 1 - r)
                                                       : static_cast<int>(r);
    char* dst = reinterpret_cast<char*>(image.ptr<float>(row));
    in.read(dst, static_cast<std::streamsize>(row_floats * sizeof(float)));
    if (in.gcount() != static_cast<std::streamsize>(row_floats * sizeof(float))) {
      throw PerceptionError("'" + path + "': PFM data truncated: " + std::to_string(r) + " of " +
                            std::to_string(height) + " rows present (file cut short?)");
    }
  }
  if (in.peek() != EOF) {
    throw PerceptionError("'" + path + "': more data than the header's " + width_text + "x" +
                          height_text + (channels == 3 ? " RGB" : "") +
                          " floats (wrong size or 'Pf'/'PF' in the header?)");
  }
  if (file_little_endian != hostIsLittleEndian()) {
    uint32_t* words = reinterpret_cast<uint32_t*>(image.data);
    const size_t count = image.total() * channels;
    for (size_t i = 0; i < count; ++i) words[i] = byteSwap(words[i]);
  }
  return image;
}

void writePfm(const std::string& path, const cv::Mat& image, PfmRowOrder order) {
  if (image.empty() || (image.type() != CV_32FC1 && image.type() != CV_32FC3)) {
    throw PerceptionError("writePfm('" + path + "'): image must be a non-empty CV_32FC1 or CV_32FC3");
  }
  if (!hostIsLittleEndian()) throw PerceptionError("writePfm: big-endian hosts are not supported");
  std::ofstream out(path, std::ios::binary);
  if (!out) throw PerceptionError("cannot write PFM file '" + path + "'");
  out << (image.channels() == 3 ? "PF" : "Pf") << "\n"
      << image.cols << " " << image.rows << "\n-1.000000\n";
  const size_t row_bytes = static_cast<size_t>(image.cols) * image.channels() * sizeof(float);
  for (int r = 0; r < image.rows; ++r) {
    const int row = order == PfmRowOrder::kBottomToTop ? image.rows - 1 - r : r;
    out.write(reinterpret_cast<const char*>(image.ptr<float>(row)),
              static_cast<std::streamsize>(row_bytes));
  }
  if (!out) throw PerceptionError("error writing PFM file '" + path + "'");
}

}  // namespace unik::perception
