#include "unik_search/core/geo.hpp"

#include <algorithm>
#include <array>
#include <cmath>

namespace unik {

namespace {

constexpr double kA = 6378137.0;             // [m] WGS84 semi-major axis
constexpr double kF = 1.0 / 298.257223563;   // WGS84 flattening
constexpr double kK0 = 0.9996;               // UTM central scale
constexpr double kFalseEasting = 500000.0;   // [m]
constexpr double kFalseNorthingSouth = 1e7;  // [m]
constexpr double kDeg = M_PI / 180.0;

struct Series {
  double n, big_a;
  std::array<double, 3> alpha, beta, delta;
};

const Series& series() {
  static const Series s = [] {
    const double n = kF / (2.0 - kF), n2 = n * n, n3 = n2 * n;
    Series r;
    r.n = n;
    r.big_a = kA / (1.0 + n) * (1.0 + n2 / 4.0 + n2 * n2 / 64.0);
    r.alpha = {n / 2.0 - 2.0 * n2 / 3.0 + 5.0 * n3 / 16.0, 13.0 * n2 / 48.0 - 3.0 * n3 / 5.0, 61.0 * n3 / 240.0};
    r.beta = {n / 2.0 - 2.0 * n2 / 3.0 + 37.0 * n3 / 96.0, n2 / 48.0 + n3 / 15.0, 17.0 * n3 / 480.0};
    r.delta = {2.0 * n - 2.0 * n2 / 3.0 - 2.0 * n3, 7.0 * n2 / 3.0 - 8.0 * n3 / 5.0, 56.0 * n3 / 15.0};
    return r;
  }();
  return s;
}

double centralMeridianRad(int zone) { return (6.0 * zone - 183.0) * kDeg; }

}  // namespace

std::string UtmCoordinate::validate() const {
  if (zone < 1 || zone > 60) return "UTM zone must be in 1..60, got " + std::to_string(zone);
  if (!std::isfinite(easting_m) || !std::isfinite(northing_m)) return "UTM easting and northing must be finite";
  if (easting_m < 0.0 || easting_m > 1e6) {
    return "UTM easting " + std::to_string(easting_m) + " m is outside [0, 1000000] m";
  }
  if (north ? (northing_m < 0.0 || northing_m > 9.4e6) : (northing_m < 1e6 || northing_m > 1e7)) {
    return "UTM northing " + std::to_string(northing_m) + " m is outside the " +
           (north ? "northern hemisphere's [0, 9400000]" : "southern hemisphere's [1000000, 10000000]") + " m";
  }
  return {};
}

std::string GeoPoint::validate() const {
  if (!(latitude_deg >= -90.0 && latitude_deg <= 90.0)) {
    return "latitude " + std::to_string(latitude_deg) + " is not in [-90, 90] deg";
  }
  if (!(longitude_deg >= -180.0 && longitude_deg <= 180.0)) {
    return "longitude " + std::to_string(longitude_deg) + " is not in [-180, 180] deg";
  }
  return {};
}

UtmPoint utmToGeo(const UtmCoordinate& utm) {
  const Series& s = series();
  const double xi = (utm.northing_m - (utm.north ? 0.0 : kFalseNorthingSouth)) / (kK0 * s.big_a);
  const double eta = (utm.easting_m - kFalseEasting) / (kK0 * s.big_a);
  double xi_p = xi, eta_p = eta, sigma_p = 1.0, tau_p = 0.0;
  for (int j = 1; j <= 3; ++j) {
    const double b = s.beta[static_cast<size_t>(j - 1)];
    xi_p -= b * std::sin(2 * j * xi) * std::cosh(2 * j * eta);
    eta_p -= b * std::cos(2 * j * xi) * std::sinh(2 * j * eta);
    sigma_p -= 2 * j * b * std::cos(2 * j * xi) * std::cosh(2 * j * eta);
    tau_p += 2 * j * b * std::sin(2 * j * xi) * std::sinh(2 * j * eta);
  }
  const double chi = std::asin(std::sin(xi_p) / std::cosh(eta_p));
  double phi = chi;
  for (int j = 1; j <= 3; ++j) phi += s.delta[static_cast<size_t>(j - 1)] * std::sin(2 * j * chi);
  const double dlambda = std::atan2(std::sinh(eta_p), std::cos(xi_p));
  UtmPoint p;
  p.utm = utm;
  p.geo.latitude_deg = phi / kDeg;
  p.geo.longitude_deg = std::remainder(centralMeridianRad(utm.zone) + dlambda, 2.0 * M_PI) / kDeg;
  const double q = (1.0 - s.n) / (1.0 + s.n) * std::tan(phi);
  p.scale = kK0 * s.big_a / kA *
            std::sqrt((1.0 + q * q) * (std::cos(xi_p) * std::cos(xi_p) + std::sinh(eta_p) * std::sinh(eta_p)) /
                      (sigma_p * sigma_p + tau_p * tau_p));
  const double tt = std::tan(xi_p) * std::tanh(eta_p);
  p.convergence_rad = std::atan2(tau_p + sigma_p * tt, sigma_p - tau_p * tt);
  return p;
}

UtmPoint geoToUtm(const GeoPoint& geo, int zone) {
  const Series& s = series();
  if (zone == 0) zone = std::clamp(static_cast<int>(std::floor((geo.longitude_deg + 180.0) / 6.0)) + 1, 1, 60);
  const double phi = geo.latitude_deg * kDeg;
  const double dlambda = std::remainder(geo.longitude_deg * kDeg - centralMeridianRad(zone), 2.0 * M_PI);
  const double c = 2.0 * std::sqrt(s.n) / (1.0 + s.n);
  const double t = std::sinh(std::atanh(std::sin(phi)) - c * std::atanh(c * std::sin(phi)));
  const double xi_p = std::atan2(t, std::cos(dlambda));
  const double eta_p = std::atanh(std::sin(dlambda) / std::sqrt(1.0 + t * t));
  double xi = xi_p, eta = eta_p, sigma = 1.0, tau = 0.0;
  for (int j = 1; j <= 3; ++j) {
    const double a = s.alpha[static_cast<size_t>(j - 1)];
    xi += a * std::sin(2 * j * xi_p) * std::cosh(2 * j * eta_p);
    eta += a * std::cos(2 * j * xi_p) * std::sinh(2 * j * eta_p);
    sigma += 2 * j * a * std::cos(2 * j * xi_p) * std::cosh(2 * j * eta_p);
    tau += 2 * j * a * std::sin(2 * j * xi_p) * std::sinh(2 * j * eta_p);
  }
  UtmPoint p;
  p.geo = geo;
  p.utm.zone = zone;
  p.utm.north = geo.latitude_deg >= 0.0;
  p.utm.easting_m = kFalseEasting + kK0 * s.big_a * eta;
  p.utm.northing_m = (p.utm.north ? 0.0 : kFalseNorthingSouth) + kK0 * s.big_a * xi;
  const double q = (1.0 - s.n) / (1.0 + s.n) * std::tan(phi);
  p.scale = kK0 * s.big_a / kA *
            std::sqrt((1.0 + q * q) * (sigma * sigma + tau * tau) / (t * t + std::cos(dlambda) * std::cos(dlambda)));
  const double r = std::sqrt(1.0 + t * t), tl = std::tan(dlambda);
  p.convergence_rad = std::atan2(tau * r + sigma * t * tl, sigma * r - tau * t * tl);
  return p;
}

double trueYawFromGridYaw(double grid_yaw_rad, double convergence_rad) {
  // Grid north lies convergence_rad clockwise of true north, so every grid
  // direction is that much clockwise (smaller counter-clockwise yaw) of the
  // true direction with the same grid angle.
  return std::remainder(grid_yaw_rad - convergence_rad, 2.0 * M_PI);
}

}  // namespace unik
