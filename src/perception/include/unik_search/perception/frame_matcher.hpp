#pragma once
// Pairs a colour image, a depth image and a camera info that carry the same
// stamp (an RGB-D camera stamps all three of one exposure alike). Keeps only
// the newest of each stream: a message older than the newest stamp seen on
// any stream can never be completed (each stream arrives in order) and is
// dropped and counted, so nothing is ever queued. ROS-free: stamps are
// integers [ns], messages any movable type (shared pointers in the node).
// A stamp more than `backward_jump_ns` older than the newest restarts the
// matcher (a replayed bag looping, a restarted simulation clock).
#include <algorithm>
#include <array>
#include <cstdint>
#include <optional>

namespace unik::perception {

enum class FrameStream { kColor = 0, kDepth = 1, kInfo = 2 };
constexpr int kFrameStreamCount = 3;
inline const char* toString(FrameStream stream) {
  switch (stream) {
    case FrameStream::kColor: return "colour image";
    case FrameStream::kDepth: return "depth image";
    case FrameStream::kInfo: return "camera info";
  }
  return "invalid";
}

template <class Color, class Depth, class Info>
class FrameMatcher {
 public:
  struct Frame {
    uint64_t stamp_ns = 0;
    Color color;
    Depth depth;
    Info info;
  };

  explicit FrameMatcher(uint64_t backward_jump_ns = 1000000000ULL) : backward_jump_ns_(backward_jump_ns) {}

  // Each returns the completed frame when this message completes one.
  std::optional<Frame> addColor(uint64_t stamp_ns, Color color) {
    color_ = std::move(color);
    return settle(FrameStream::kColor, stamp_ns);
  }
  std::optional<Frame> addDepth(uint64_t stamp_ns, Depth depth) {
    depth_ = std::move(depth);
    return settle(FrameStream::kDepth, stamp_ns);
  }
  std::optional<Frame> addInfo(uint64_t stamp_ns, Info info) {
    info_ = std::move(info);
    return settle(FrameStream::kInfo, stamp_ns);
  }

  // Messages of a stream dropped without a partner (superseded or too old).
  uint64_t dropped(FrameStream stream) const { return dropped_[static_cast<size_t>(stream)]; }
  uint64_t matched() const { return matched_; }
  uint64_t restarts() const { return restarts_; }

 private:
  void drop(size_t s) {
    stamps_[s].reset();
    if (s == 0) color_.reset();
    if (s == 1) depth_.reset();
    if (s == 2) info_.reset();
    ++dropped_[s];
  }

  std::optional<Frame> settle(FrameStream added, uint64_t stamp_ns) {
    const size_t a = static_cast<size_t>(added);
    // A message replaced unused in its own slot was superseded (its value
    // is already overwritten).
    if (stamps_[a]) ++dropped_[a];
    stamps_[a] = stamp_ns;
    if (stamp_ns + backward_jump_ns_ < newest_ns_) {
      // Time went back: forget the newer partners so this message can match.
      for (size_t s = 0; s < stamps_.size(); ++s) {
        if (s != a && stamps_[s]) drop(s);
      }
      newest_ns_ = stamp_ns;
      ++restarts_;
    }
    newest_ns_ = std::max(newest_ns_, stamp_ns);
    for (size_t s = 0; s < stamps_.size(); ++s) {
      if (stamps_[s] && *stamps_[s] < newest_ns_) drop(s);
    }
    if (!color_ || !depth_ || !info_) return std::nullopt;
    Frame frame{newest_ns_, std::move(*color_), std::move(*depth_), std::move(*info_)};
    color_.reset();
    depth_.reset();
    info_.reset();
    stamps_ = {};
    ++matched_;
    return frame;
  }

  uint64_t backward_jump_ns_;
  std::optional<Color> color_;
  std::optional<Depth> depth_;
  std::optional<Info> info_;
  std::array<std::optional<uint64_t>, kFrameStreamCount> stamps_{};
  std::array<uint64_t, kFrameStreamCount> dropped_{0, 0, 0};
  uint64_t newest_ns_ = 0;
  uint64_t matched_ = 0;
  uint64_t restarts_ = 0;
};

}  // namespace unik::perception
