// unik_geo: the grid's map origin given in UTM as the latitude, longitude and
// yaw from true east that scripts/belief_geojson.py places a grid by (and the
// reverse), with unik_core's UTM projection (src/core/include/unik_search/core/geo.hpp).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <sstream>
#include <string>
#include <vector>

#include "unik_search/core/geo.hpp"

namespace {

const char* kUsage = R"(usage: unik_geo --utm ZONE{N|S},EASTING,NORTHING[,GRID_YAW_DEG]
       unik_geo --latlon LAT,LON
  --utm     prints LAT,LON,YAW_DEG: the point in WGS84 [deg] and the yaw
            [deg, counter-clockwise from true east] of a direction
            GRID_YAW_DEG (default 0) counter-clockwise from UTM grid east
            there (the meridian convergence applied), e.g. 38N,444140.54,3684706.36
  --latlon  prints ZONE{N|S},EASTING,NORTHING in the point's standard zone
Exit status: 0; 2 on bad arguments, with a message naming what is wrong.
)";

bool parseDouble(const std::string& text, double* value) {
  char* end = nullptr;
  *value = std::strtod(text.c_str(), &end);
  return !text.empty() && end && *end == '\0' && std::isfinite(*value);
}

std::vector<std::string> split(const std::string& text) {
  std::vector<std::string> parts;
  std::stringstream in(text);
  std::string part;
  while (std::getline(in, part, ',')) parts.push_back(part);
  return parts;
}

int fail(const std::string& why) {
  std::fprintf(stderr, "unik_geo: %s\n%s", why.c_str(), kUsage);
  return 2;
}

int fromUtm(const std::string& text) {
  const std::vector<std::string> parts = split(text);
  if (parts.size() != 3 && parts.size() != 4) return fail("--utm '" + text + "' is not ZONE{N|S},EASTING,NORTHING[,YAW]");
  const std::string& zone = parts[0];
  const char hemisphere = zone.empty() ? '\0' : zone.back();
  if (hemisphere != 'N' && hemisphere != 'n' && hemisphere != 'S' && hemisphere != 's') {
    return fail("--utm zone '" + zone + "' does not end in N or S (the hemisphere)");
  }
  double zone_number = 0.0;
  unik::UtmCoordinate utm;
  double yaw_deg = 0.0;
  if (!parseDouble(zone.substr(0, zone.size() - 1), &zone_number) || zone_number != std::floor(zone_number)) {
    return fail("--utm zone '" + zone + "' is not a number 1..60 followed by N or S");
  }
  utm.zone = static_cast<int>(std::clamp(zone_number, -1.0, 61.0));
  utm.north = hemisphere == 'N' || hemisphere == 'n';
  if (!parseDouble(parts[1], &utm.easting_m)) return fail("--utm easting '" + parts[1] + "' is not a number [m]");
  if (!parseDouble(parts[2], &utm.northing_m)) return fail("--utm northing '" + parts[2] + "' is not a number [m]");
  if (parts.size() == 4 && !parseDouble(parts[3], &yaw_deg)) return fail("--utm yaw '" + parts[3] + "' is not a number [deg]");
  if (const std::string e = utm.validate(); !e.empty()) return fail("--utm: " + e);
  const unik::UtmPoint p = unik::utmToGeo(utm);
  const double yaw = unik::trueYawFromGridYaw(yaw_deg * M_PI / 180.0, p.convergence_rad) * 180.0 / M_PI;
  std::printf("%.10f,%.10f,%.8f\n", p.geo.latitude_deg, p.geo.longitude_deg, yaw);
  return 0;
}

int fromLatLon(const std::string& text) {
  const std::vector<std::string> parts = split(text);
  unik::GeoPoint geo;
  if (parts.size() != 2 || !parseDouble(parts[0], &geo.latitude_deg) || !parseDouble(parts[1], &geo.longitude_deg)) {
    return fail("--latlon '" + text + "' is not LAT,LON");
  }
  if (const std::string e = geo.validate(); !e.empty()) return fail("--latlon: " + e);
  if (geo.latitude_deg < -80.0 || geo.latitude_deg > 84.0) return fail("--latlon: UTM covers latitudes -80..84 deg only");
  const unik::UtmPoint p = unik::geoToUtm(geo);
  std::printf("%d%c,%.3f,%.3f\n", p.utm.zone, p.utm.north ? 'N' : 'S', p.utm.easting_m, p.utm.northing_m);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  const std::vector<std::string> args(argv + 1, argv + argc);
  if (args.size() == 1 && (args[0] == "-h" || args[0] == "--help")) {
    std::fputs(kUsage, stdout);
    return 0;
  }
  if (args.size() != 2) return fail("expected one of --utm or --latlon with its value");
  if (args[0] == "--utm") return fromUtm(args[1]);
  if (args[0] == "--latlon") return fromLatLon(args[1]);
  return fail("unknown option '" + args[0] + "'");
}
