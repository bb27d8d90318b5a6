// The PROJ frames: ENU round trips and known distances, UTM zones, the CRS
// spellings of OpenDroneMap's gcp_list.txt, and unknown CRSs refused.
#include "pipeline/georeference/geodetic_frame.h"

#include <gtest/gtest.h>

#include "pipeline/base/error.h"

namespace vantage {
namespace {

const GeodeticPoint kLund{55.698, 13.195, 40.0};

TEST(LocalFrame, OriginIsZeroAndRoundTripsToAMillimetre) {
  const LocalFrame frame(kLund);
  EXPECT_LT(frame.ToEnu(kLund).norm(), 1e-6);
  const Eigen::Vector3d enu(1234.5, -876.25, 31.75);
  const GeodeticPoint g = frame.ToGeodetic(enu);
  EXPECT_LT((frame.ToEnu(g) - enu).norm(), 1e-3);
}

TEST(LocalFrame, AxesPointEastNorthUp) {
  const LocalFrame frame(kLund);
  // 0.001 degrees of latitude is ~111.3 m north (WGS84 meridian arc at
  // 55.7 degrees: 111.33 km per degree); of longitude ~62.8 m east.
  GeodeticPoint north = kLund;
  north.latitude_deg += 0.001;
  const Eigen::Vector3d n = frame.ToEnu(north);
  EXPECT_NEAR(n.y(), 111.33, 0.05);
  EXPECT_NEAR(n.x(), 0, 1e-6);
  GeodeticPoint east = kLund;
  east.longitude_deg += 0.001;
  const Eigen::Vector3d e = frame.ToEnu(east);
  EXPECT_NEAR(e.x(), 62.8, 0.1);
  EXPECT_NEAR(e.y(), 0, 0.01);
  GeodeticPoint up = kLund;
  up.height_m += 10;
  EXPECT_NEAR(frame.ToEnu(up).z(), 10, 1e-6);
}

TEST(ProjectedCrs, UtmZoneOfLundIs33North) {
  const ProjectedCrs utm = ProjectedCrs::UtmAt(kLund);
  EXPECT_EQ(utm.definition(), "EPSG:32633");
  EXPECT_NE(utm.name().find("UTM zone 33N"), std::string::npos);
  EXPECT_NE(utm.wkt2().find("PROJCRS"), std::string::npos);
  EXPECT_NE(utm.wkt1_esri().find("PROJCS"), std::string::npos);
  const Eigen::Vector3d en = utm.FromGeodetic(kLund);
  // Lund lies west of zone 33's central meridian (15 E), ~6.17 Mm north.
  EXPECT_GT(en.x(), 300000);
  EXPECT_LT(en.x(), 500000);
  EXPECT_NEAR(en.y(), 6.173e6, 5e3);
  EXPECT_DOUBLE_EQ(en.z(), 40.0);  // the height passes through
  const ProjectedCrs south = ProjectedCrs::UtmAt({-33.9, 18.4, 0});
  EXPECT_EQ(south.definition(), "EPSG:32734");
}

TEST(ProjectedCrs, RefusesAGeographicOrUnknownCrs) {
  try {
    ProjectedCrs::FromDefinition("EPSG:4326", "--crs");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("not a projected CRS"),
              std::string::npos);
  }
  EXPECT_THROW(ProjectedCrs::FromDefinition("EPSG:99999999", "--crs"),
               InputError);
}

TEST(CrsToWgs84, ReadsOpenDroneMapSpellings) {
  const ProjectedCrs utm = ProjectedCrs::UtmAt(kLund);
  const Eigen::Vector3d en = utm.FromGeodetic(kLund);
  for (const char* spelling :
       {"EPSG:32633", "WGS84 UTM 33N", "+proj=utm +zone=33 +datum=WGS84"}) {
    const GeodeticPoint g = CrsToWgs84(spelling, "test").Convert(en);
    EXPECT_NEAR(g.latitude_deg, kLund.latitude_deg, 1e-9) << spelling;
    EXPECT_NEAR(g.longitude_deg, kLund.longitude_deg, 1e-9) << spelling;
    EXPECT_NEAR(g.height_m, kLund.height_m, 1e-9) << spelling;
  }
  // WGS84: longitude, latitude, height, as OpenDroneMap writes them.
  const GeodeticPoint g =
      CrsToWgs84("WGS84", "test")
          .Convert({kLund.longitude_deg, kLund.latitude_deg, kLund.height_m});
  EXPECT_NEAR(g.latitude_deg, kLund.latitude_deg, 1e-12);
  EXPECT_NEAR(g.longitude_deg, kLund.longitude_deg, 1e-12);
}

TEST(CrsToWgs84, UnknownCrsIsOneLineNamingIt) {
  try {
    CrsToWgs84("EPSG:NOPE", "gcp_list.txt:1");
    FAIL();
  } catch (const InputError& e) {
    const std::string what = e.what();
    EXPECT_EQ(what.rfind("gcp_list.txt:1: unknown coordinate reference "
                         "system 'EPSG:NOPE'",
                         0),
              0u)
        << what;
    EXPECT_EQ(what.find('\n'), std::string::npos);
  }
}

}  // namespace
}  // namespace vantage
