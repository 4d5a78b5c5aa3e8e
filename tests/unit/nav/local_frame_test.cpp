// The local frame against independent geodesy: GeographicLib's geodesic solution (Karney's
// algorithm, not the tangent plane) for kilometres, the meridian and prime-vertical radii of
// curvature for metres; round trips; and every bad input refused with a message saying what.

#include "harbour/common/error.hpp"
#include "harbour/nav/local_frame.hpp"

#include <gtest/gtest.h>

#include <GeographicLib/Geodesic.hpp>
#include <cmath>
#include <limits>
#include <numbers>
#include <string>

namespace {

using harbour::nav::datum;
using harbour::nav::local_frame;

constexpr double deg = std::numbers::pi / 180.0;

TEST(LocalFrame, MatchesGeodesicOverOneKilometre)
{
    const GeographicLib::Geodesic& geod = GeographicLib::Geodesic::WGS84();
    for (const double lat0 : {0.0, 34.7175, 52.85, -45.0, 70.0}) {
        const local_frame frame{datum{lat0, 5.3}};
        for (double azi = 0.0; azi < 360.0; azi += 15.0) {
            double lat = 0.0, lon = 0.0;
            geod.Direct(lat0, 5.3, azi, 1000.0, lat, lon);
            const auto p = frame.forward(lat, lon);
            // On the tangent plane a point 1 km away along a geodesic of azimuth α sits at
            // 1 km · (cos α, sin α) to within R sin(d/R) − d ≈ 4 µm and the surface's tilt.
            EXPECT_NEAR(p.x_m, 1000.0 * std::cos(azi * deg), 0.01) << lat0 << " " << azi;
            EXPECT_NEAR(p.y_m, 1000.0 * std::sin(azi * deg), 0.01) << lat0 << " " << azi;
        }
    }
}

TEST(LocalFrame, SmallOffsetsFollowTheRadiiOfCurvature)
{
    // WGS-84: M = a(1−e²)/(1−e² sin²φ)^{3/2} north, N cos φ = a cos φ/√(1−e² sin²φ) east.
    const double a = 6378137.0, f = 1.0 / 298.257223563, e2 = f * (2.0 - f);
    const double lat0 = 52.85, lon0 = 5.31;
    const double s2 = std::pow(std::sin(lat0 * deg), 2);
    const double m = a * (1.0 - e2) / std::pow(1.0 - e2 * s2, 1.5);
    const double n = a / std::sqrt(1.0 - e2 * s2);
    const local_frame frame{datum{lat0, lon0}};
    const double dlat = 5.0e-5, dlon = -8.0e-5; // about 5.6 m north, 5.4 m west
    const auto p = frame.forward(lat0 + dlat, lon0 + dlon);
    EXPECT_NEAR(p.x_m, m * dlat * deg, 1e-3);
    EXPECT_NEAR(p.y_m, n * std::cos(lat0 * deg) * dlon * deg, 1e-3);
    EXPECT_LT(p.y_m, 0.0); // west is negative y
}

TEST(LocalFrame, ReverseInvertsForward)
{
    const local_frame frame{datum{34.7175, 135.3325, 2.0}};
    for (const double x : {-3000.0, -10.0, 0.0, 75.0, 2500.0}) {
        for (const double y : {-2000.0, 0.0, 35.0, 4000.0}) {
            const auto g = frame.reverse(x, y);
            const auto p = frame.forward(g);
            EXPECT_NEAR(p.x_m, x, 1e-6);
            EXPECT_NEAR(p.y_m, y, 1e-6);
        }
    }
    const auto origin = frame.reverse(0.0, 0.0);
    EXPECT_NEAR(origin.lat_deg, 34.7175, 1e-12);
    EXPECT_NEAR(origin.lon_deg, 135.3325, 1e-12);
}

template <class Error, class F> std::string message_of(F f)
{
    try {
        f();
    } catch (const Error& e) {
        return e.what();
    }
    ADD_FAILURE() << "no exception";
    return "";
}

TEST(LocalFrame, RefusesBadInputSayingWhatIsWrong)
{
    using harbour::common::domain_error;
    using harbour::common::input_error;
    const double nan = std::numeric_limits<double>::quiet_NaN();
    EXPECT_NE(message_of<input_error>([&] {
        local_frame{datum{nan, 0.0}};
    }).find("latitude"),
        std::string::npos);
    EXPECT_NE(message_of<input_error>([] {
        local_frame{datum{90.0, 0.0}};
    }).find("pole"),
        std::string::npos);
    EXPECT_NE(message_of<input_error>([] {
        local_frame{datum{10.0, 181.0}};
    }).find("longitude"),
        std::string::npos);
    EXPECT_THROW(local_frame(datum{10.0, 10.0, nan}), input_error);

    const local_frame frame{datum{50.0, -8.0}};
    EXPECT_NE(
        message_of<domain_error>([&] { frame.forward(91.0, -8.0); }).find("91"), std::string::npos);
    EXPECT_NE(message_of<domain_error>([&] { frame.forward(50.0, nan); }).find("longitude"),
        std::string::npos);
    EXPECT_NE(message_of<domain_error>([&] { frame.forward(-50.0, 172.0); }).find("km"),
        std::string::npos);
    EXPECT_THROW(frame.reverse(nan, 0.0), domain_error);
    EXPECT_THROW(frame.reverse(0.0, 2.0e6), domain_error);
    EXPECT_NO_THROW(frame.forward(50.5, -7.5));
}

} // namespace
