#include "unik_search/lcm/lcm_transport.hpp"

#include <dlfcn.h>

#include <chrono>
#include <cmath>

#include <lcm/lcm-cpp.hpp>

namespace unik::team {

std::string lcmVersionInfo() {
#ifdef LCM_VERSION_MAJOR
  std::string version = std::to_string(LCM_VERSION_MAJOR) + "." + std::to_string(LCM_VERSION_MINOR) +
                        "." + std::to_string(LCM_VERSION_PATCH);
#else
  std::string version = "< 1.4 (no lcm_version.h)";
#endif
  Dl_info info{};
  if (dladdr(reinterpret_cast<void*>(&lcm_create), &info) != 0 && info.dli_fname) {
    version += std::string(" (liblcm from ") + info.dli_fname + ")";
  }
  return version;
}

std::string withReceiveBuffer(const std::string& url, int bytes) {
  if (url.rfind("udpm://", 0) != 0 || url.find("recv_buf_size=") != std::string::npos) return url;
  return url + (url.find('?') == std::string::npos ? "?" : "&") + "recv_buf_size=" +
         std::to_string(bytes);
}

std::unique_ptr<LcmTransport> LcmTransport::create(const std::string& url, TeamLink* link,
                                                   std::string* error) {
  auto lcm = std::make_unique<::lcm::LCM>(url);
  if (!lcm->good()) {
    *error = "LCM could not start on '" + url +
             "' (bad URL, or no multicast route: add one with ip route add 224.0.0.0/4 dev IFACE)";
    return nullptr;
  }
  return std::unique_ptr<LcmTransport>(new LcmTransport(std::move(lcm), link));
}

LcmTransport::LcmTransport(std::unique_ptr<::lcm::LCM> lcm, TeamLink* link)
    : lcm_(std::move(lcm)), link_(link) {
  const TeamLinkParams& p = link_->params();
  for (const std::string& channel :
       {p.measurementChannel(), p.heartbeatChannel(), p.requestChannel(), p.operatorChannel()}) {
    lcm_->subscribe(channel, &LcmTransport::onRaw, this);
  }
}

LcmTransport::~LcmTransport() { stop(); }

void LcmTransport::onRaw(const ::lcm::ReceiveBuffer* rbuf, const std::string& channel) {
  link_->onPacket(channel, static_cast<const uint8_t*>(rbuf->data), rbuf->data_size, nowMicros());
}

bool LcmTransport::publish(const std::string& channel, const std::vector<uint8_t>& bytes) {
  return lcm_->publish(channel, bytes.data(), static_cast<unsigned int>(bytes.size())) == 0;
}

void LcmTransport::start(double tick_period_s) {
  if (running_.exchange(true)) return;
  thread_ = std::thread([this, tick_period_s] { run(tick_period_s); });
}

void LcmTransport::stop() {
  running_ = false;
  if (thread_.joinable()) thread_.join();
}

void LcmTransport::run(double tick_period_s) {
  const auto period = std::chrono::microseconds(static_cast<int64_t>(tick_period_s * 1e6));
  auto next_tick = std::chrono::steady_clock::now();
  while (running_) {
    const auto now = std::chrono::steady_clock::now();
    if (now >= next_tick) {
      link_->tick(nowMicros(), *this);
      next_tick = now + period;
    }
    const auto wait = std::chrono::duration_cast<std::chrono::milliseconds>(next_tick - now);
    // handleTimeout returns 0 on timeout, < 0 on error; either way we loop.
    if (lcm_->handleTimeout(static_cast<int>(std::max<int64_t>(1, wait.count()))) < 0) {
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
  }
}

}  // namespace unik::team
