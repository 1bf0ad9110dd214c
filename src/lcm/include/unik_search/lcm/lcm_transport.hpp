#pragma once
// Runs a TeamLink over LCM on a thread of its own: subscribes to the team
// channels (raw bytes, decoded only after TeamLink's checks), polls with a
// timeout so it stops promptly, and publishes what tick() hands it,
// counting failed publishes.
#include <atomic>
#include <memory>
#include <string>
#include <thread>

#include "unik_search/lcm/team_link.hpp"

namespace lcm {
class LCM;
class ReceiveBuffer;
}  // namespace lcm

namespace unik::team {

// "1.5.3 (liblcm from /path/liblcm.so.1)": the LCM version compiled against
// and the library file actually loaded.
std::string lcmVersionInfo();

// Adds recv_buf_size=bytes to a udpm:// URL that has none (LCM's default
// kernel buffer drops bursts); other URLs are returned as they are.
std::string withReceiveBuffer(const std::string& url, int bytes);

class LcmTransport : public PacketSink {
 public:
  // Null with *error when LCM cannot be created on `url` (good() false).
  static std::unique_ptr<LcmTransport> create(const std::string& url, TeamLink* link,
                                              std::string* error);
  ~LcmTransport() override;

  // Starts the network thread: receive, then tick every tick_period_s [s].
  void start(double tick_period_s = 0.02);
  void stop();
  bool publish(const std::string& channel, const std::vector<uint8_t>& bytes) override;

 private:
  LcmTransport(std::unique_ptr<::lcm::LCM> lcm, TeamLink* link);
  void onRaw(const ::lcm::ReceiveBuffer* rbuf, const std::string& channel);
  void run(double tick_period_s);

  std::unique_ptr<::lcm::LCM> lcm_;
  TeamLink* link_;
  std::atomic<bool> running_{false};
  std::thread thread_;
};

}  // namespace unik::team
