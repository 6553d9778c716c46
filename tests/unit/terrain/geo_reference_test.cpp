// GeoReference: pixel-centre rule, local origin, pixel coordinates, south-up rasters.
#include <gtest/gtest.h>

#include "sphflood/terrain/geo_reference.hpp"

using sphflood::Vec2;
using sphflood::terrain::GeoReference;

TEST(GeoReference, PixelCentresAreHalfACellFromTheCorner) {
  GeoReference geo;
  geo.geotransform = {453060.0, 90.0, 0.0, 4451310.0, 0.0, -90.0};
  geo.width = 190;
  geo.height = 150;
  geo.set_origin_lower_left();
  EXPECT_DOUBLE_EQ(geo.origin.x(), 453060.0);
  EXPECT_DOUBLE_EQ(geo.origin.y(), 4451310.0 - 150 * 90.0);
  const Vec2 c = geo.cell_centre_map(0, 0);
  EXPECT_DOUBLE_EQ(c.x(), 453060.0 + 45.0);
  EXPECT_DOUBLE_EQ(c.y(), 4451310.0 - 45.0);
  const Vec2 local = geo.cell_centre_local(3, 7);
  const Vec2 pix = geo.pixel_of_local(local);
  EXPECT_NEAR(pix.x(), 3.5, 1e-12);
  EXPECT_NEAR(pix.y(), 7.5, 1e-12);
  EXPECT_EQ(geo.to_map(geo.to_local(Vec2(460000.0, 4440000.0))), Vec2(460000.0, 4440000.0));
}

TEST(GeoReference, SouthUpRasterExtent) {
  GeoReference geo;
  geo.geotransform = {100.0, 2.0, 0.0, 50.0, 0.0, 2.0};  // rows go north
  geo.width = 10;
  geo.height = 5;
  const auto e = geo.extent();
  EXPECT_DOUBLE_EQ(e[0], 100.0);
  EXPECT_DOUBLE_EQ(e[1], 50.0);
  EXPECT_DOUBLE_EQ(e[2], 120.0);
  EXPECT_DOUBLE_EQ(e[3], 60.0);
  geo.set_origin_lower_left();
  EXPECT_NEAR(geo.cell_centre_local(0, 0).y(), 1.0, 1e-12);
}
