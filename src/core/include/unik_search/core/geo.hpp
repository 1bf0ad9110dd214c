#pragma once
// The grid's map frame on the Earth (ROS-free): UTM <-> WGS84 geographic
// coordinates (transverse Mercator by Krueger's series to third order in n,
// as in Karney 2011, "Transverse Mercator with an accuracy of a few
// nanometers"; better than 1 mm within 3000 km of the central meridian),
// with the meridian convergence and point scale a map origin needs.
#include <string>

namespace unik {

struct UtmCoordinate {
  int zone = 0;            // 1..60
  bool north = true;       // hemisphere: false = south (false northing 10 000 km)
  double easting_m = 0.0;  // [m] false easting 500 km at the central meridian
  double northing_m = 0.0;
  // Empty when usable, else what is wrong (zone, hemisphere range, finite).
  std::string validate() const;
};

struct GeoPoint {
  double latitude_deg = 0.0;   // WGS84, north positive
  double longitude_deg = 0.0;  // WGS84, east positive
  std::string validate() const;  // latitude in [-90, 90], longitude in [-180, 180]
};

// A point with the projection's local properties there.
struct UtmPoint {
  GeoPoint geo;
  UtmCoordinate utm;
  double convergence_rad = 0.0;  // bearing of grid north clockwise from true north
  double scale = 1.0;            // UTM metres per ground metre (0.9996 on the central meridian)
};

// The UTM coordinate's geographic position. The coordinate must be valid.
UtmPoint utmToGeo(const UtmCoordinate& utm);
// The point's UTM coordinate in `zone` (0: its standard zone, without the
// Norway/Svalbard exceptions). Latitude must be within [-80, 84].
UtmPoint geoToUtm(const GeoPoint& geo, int zone = 0);

// The yaw of a direction from true east (counter-clockwise) given its yaw
// from UTM grid east at a point of convergence `convergence_rad`.
double trueYawFromGridYaw(double grid_yaw_rad, double convergence_rad);

}  // namespace unik
