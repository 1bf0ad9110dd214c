#pragma once
// Portable random numbers: the same seed gives the same stream with any
// standard library (std::normal_distribution is implementation-defined).
#include <cstdint>
#include <random>

namespace unik {

class Rng {
 public:
  explicit Rng(uint64_t seed) : engine_(seed) {}

  // Uniform in [0, 1).
  double uniform() { return static_cast<double>(engine_() >> 11) * 0x1.0p-53; }
  // Uniform integer in [0, n); n > 0. Rejection sampling, no modulo bias.
  uint64_t uniformInt(uint64_t n);
  // Standard normal (Marsaglia polar method, one value per call).
  double normal();
  double normal(double mean, double stddev) { return mean + stddev * normal(); }
  uint64_t next() { return engine_(); }

 private:
  std::mt19937_64 engine_;
  bool has_spare_ = false;
  double spare_ = 0.0;
};

// Deterministic seed for an independent sub-stream (trial, agent, method...),
// SplitMix64 mixing so neighbouring ids give unrelated streams.
uint64_t deriveSeed(uint64_t base, uint64_t a, uint64_t b = 0, uint64_t c = 0);

}  // namespace unik
