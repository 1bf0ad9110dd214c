#include "unik_search/core/rng.hpp"

#include <cmath>

namespace unik {

uint64_t Rng::uniformInt(uint64_t n) {
  // Largest multiple of n representable; reject draws above it.
  const uint64_t limit = UINT64_MAX - (UINT64_MAX % n);
  uint64_t draw = engine_();
  while (draw >= limit) draw = engine_();
  return draw % n;
}

double Rng::normal() {
  if (has_spare_) {
    has_spare_ = false;
    return spare_;
  }
  double u = 0.0;
  double v = 0.0;
  double s = 0.0;
  do {
    u = 2.0 * uniform() - 1.0;
    v = 2.0 * uniform() - 1.0;
    s = u * u + v * v;
  } while (s >= 1.0 || s == 0.0);
  const double scale = std::sqrt(-2.0 * std::log(s) / s);
  spare_ = v * scale;
  has_spare_ = true;
  return u * scale;
}

namespace {
uint64_t splitMix64(uint64_t x) {
  x += 0x9e3779b97f4a7c15ULL;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ULL;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebULL;
  return x ^ (x >> 31);
}
}  // namespace

uint64_t deriveSeed(uint64_t base, uint64_t a, uint64_t b, uint64_t c) {
  uint64_t h = splitMix64(base);
  h = splitMix64(h ^ a);
  h = splitMix64(h ^ b);
  return splitMix64(h ^ c);
}

}  // namespace unik
