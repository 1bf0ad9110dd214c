// UTM <-> WGS84 against published reference points, the southern
// hemisphere's false northing, convergence and scale, round trips, bad input.
#include <gtest/gtest.h>

#include <cmath>

#include "unik_search/core/geo.hpp"

namespace unik {
namespace {

constexpr double kDeg = M_PI / 180.0;

// GeographicLib's GeoConvert(1) manual page (C. F. F. Karney; e.g.
// https://manpages.ubuntu.com/manpages/jammy/man1/GeoConvert.1.html, section
// "UTM/UPS"): 33.3 44.4 (33d18'N 44d24'E) is "38n 444140.54 3684706.36".
TEST(Geo, GeoConvertManualPointBothWays) {
  const UtmPoint utm = geoToUtm({33.3, 44.4});
  EXPECT_EQ(utm.utm.zone, 38);
  EXPECT_TRUE(utm.utm.north);
  EXPECT_NEAR(utm.utm.easting_m, 444140.54, 0.006);
  EXPECT_NEAR(utm.utm.northing_m, 3684706.36, 0.006);
  const UtmPoint geo = utmToGeo({38, true, 444140.54, 3684706.36});
  // 0.005 m is 4.5e-8 deg of latitude, 5.4e-8 deg of longitude there.
  EXPECT_NEAR(geo.geo.latitude_deg, 33.3, 1e-7);
  EXPECT_NEAR(geo.geo.longitude_deg, 44.4, 1e-7);
}

// Wikipedia, "Universal Transverse Mercator coordinate system" (section
// "UTM zone"): the CN Tower, 43d38'33.24"N 79d23'13.7"W, is in zone 17 at
// 630084 m east, 4833438 m north (whole metres, truncated as grid
// references are).
TEST(Geo, CnTowerToTheMetre) {
  const double lat = 43.0 + 38.0 / 60.0 + 33.24 / 3600.0;
  const double lon = -(79.0 + 23.0 / 60.0 + 13.7 / 3600.0);
  const UtmPoint utm = geoToUtm({lat, lon});
  EXPECT_EQ(utm.utm.zone, 17);
  EXPECT_EQ(std::floor(utm.utm.easting_m), 630084.0) << utm.utm.easting_m;
  EXPECT_EQ(std::floor(utm.utm.northing_m), 4833438.0) << utm.utm.northing_m;
}

TEST(Geo, SouthernHemisphereMirrorsWithTheFalseNorthing) {
  const UtmPoint south = geoToUtm({-33.3, 44.4});
  EXPECT_FALSE(south.utm.north);
  EXPECT_NEAR(south.utm.easting_m, 444140.54, 0.006);
  EXPECT_NEAR(south.utm.northing_m, 1e7 - 3684706.36, 0.006);
  const UtmPoint back = utmToGeo({38, false, 444140.54, 1e7 - 3684706.36});
  EXPECT_NEAR(back.geo.latitude_deg, -33.3, 1e-7);
  EXPECT_NEAR(back.geo.longitude_deg, 44.4, 1e-7);
  EXPECT_NEAR(back.convergence_rad, -geoToUtm({33.3, 44.4}).convergence_rad, 1e-8);
}

TEST(Geo, ConvergenceAndScale) {
  // On the central meridian: grid north is true north, scale k0.
  const UtmPoint cm = utmToGeo({32, true, 500000.0, 5000000.0});
  EXPECT_NEAR(cm.geo.longitude_deg, 9.0, 1e-12);
  EXPECT_NEAR(cm.convergence_rad, 0.0, 1e-12);
  EXPECT_NEAR(cm.scale, 0.9996, 1e-9);
  // Off it: convergence ~ atan(tan(dlon) sin(lat)) (sphere), scale ~ k0 (1 + x^2 / (2 R^2)).
  const UtmPoint p = geoToUtm({33.3, 44.4});
  EXPECT_NEAR(p.convergence_rad / kDeg, std::atan(std::tan(-0.6 * kDeg) * std::sin(33.3 * kDeg)) / kDeg, 1e-3);
  const double x = 444140.54 - 500000.0;
  EXPECT_NEAR(p.scale, 0.9996 * (1.0 + x * x / (2.0 * 6371000.0 * 6371000.0)), 2e-6);
  const UtmPoint inverse = utmToGeo(p.utm);
  EXPECT_NEAR(inverse.convergence_rad, p.convergence_rad, 1e-8);
  EXPECT_NEAR(inverse.scale, p.scale, 1e-9);
  // A grid x axis along grid north (90 deg) is 90 deg - convergence from true east.
  EXPECT_NEAR(trueYawFromGridYaw(M_PI / 2, p.convergence_rad), M_PI / 2 - p.convergence_rad, 1e-15);
}

TEST(Geo, RoundTripsAcrossAZone) {
  for (double lat : {-79.0, -45.5, -0.1, 0.0, 12.3, 60.0, 83.5}) {
    for (double dlon : {-3.0, -1.2, 0.0, 0.7, 2.99}) {
      const GeoPoint g{lat, 15.0 + dlon};  // zone 33: central meridian 15 deg
      const UtmPoint u = geoToUtm(g, 33);
      ASSERT_EQ(u.utm.validate(), "") << lat << " " << dlon;
      const UtmPoint back = utmToGeo(u.utm);
      // 1e-8 deg: about 1 mm, the third-order series' accuracy.
      EXPECT_NEAR(back.geo.latitude_deg, lat, 1e-8) << lat << " " << dlon;
      EXPECT_NEAR(back.geo.longitude_deg, 15.0 + dlon, 1e-8) << lat << " " << dlon;
    }
  }
}

TEST(Geo, BadCoordinatesAreNamed) {
  EXPECT_NE((UtmCoordinate{0, true, 500000.0, 0.0}).validate().find("zone"), std::string::npos);
  EXPECT_NE((UtmCoordinate{61, true, 500000.0, 0.0}).validate().find("zone"), std::string::npos);
  EXPECT_NE((UtmCoordinate{5, true, -1.0, 0.0}).validate().find("easting"), std::string::npos);
  EXPECT_NE((UtmCoordinate{5, false, 500000.0, 5e5}).validate().find("southern"), std::string::npos);
  EXPECT_NE((UtmCoordinate{5, true, 500000.0, std::nan("")}).validate().find("finite"), std::string::npos);
  EXPECT_EQ((UtmCoordinate{5, true, 500000.0, 0.0}).validate(), "");
  EXPECT_NE((GeoPoint{91.0, 0.0}).validate().find("latitude"), std::string::npos);
  EXPECT_NE((GeoPoint{0.0, 181.0}).validate().find("longitude"), std::string::npos);
  EXPECT_NE((GeoPoint{std::nan(""), 0.0}).validate().find("latitude"), std::string::npos);
}

}  // namespace
}  // namespace unik
