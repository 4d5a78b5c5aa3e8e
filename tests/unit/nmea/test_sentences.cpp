// Every decoded sentence type from hand-written lines, every field range check, and every reason
// parse_sentence rejects a sentence for.

#include "harbour/nmea/reader.hpp"
#include "nmea_test_util.hpp"

#include <gtest/gtest.h>

#include <string>

namespace {

using namespace harbour::nmea;
using harbour::nmea::test::decoded;
using harbour::nmea::test::reason_of;
using harbour::nmea::test::with_checksum;

parse_result parse(const std::string& body)
{
    return parse_sentence(with_checksum(body));
}

std::string reason(const std::string& body)
{
    return reason_of(parse(body));
}

TEST(NmeaSentence, RmcEveryField)
{
    const auto text
        = std::string("GPRMC,123519.25,A,4807.038,N,01131.000,E,022.4,084.4,230394,003.1,W,D");
    const auto r = parse(text);
    const auto s = decoded<rmc>(r, text);
    ASSERT_TRUE(s);
    EXPECT_EQ(std::get<sentence>(r).talker, "GP");
    EXPECT_EQ(std::get<sentence>(r).type, "RMC");
    EXPECT_EQ(std::get<sentence>(r).address(), "GPRMC");
    ASSERT_TRUE(s->time);
    EXPECT_EQ(s->time->hour, 12);
    EXPECT_EQ(s->time->minute, 35);
    EXPECT_DOUBLE_EQ(s->time->second, 19.25);
    EXPECT_EQ(s->status, 'A');
    EXPECT_DOUBLE_EQ(*s->lat_deg, 48.0 + 7.038 / 60.0);
    EXPECT_DOUBLE_EQ(*s->lon_deg, 11.0 + 31.0 / 60.0);
    EXPECT_DOUBLE_EQ(*s->sog_kn, 22.4);
    EXPECT_DOUBLE_EQ(*s->cog_true_deg, 84.4);
    ASSERT_TRUE(s->date);
    EXPECT_EQ(s->date->year, 1994);
    EXPECT_EQ(s->date->month, 3);
    EXPECT_EQ(s->date->day, 23);
    EXPECT_DOUBLE_EQ(*s->magnetic_variation_deg, -3.1);
    EXPECT_EQ(s->mode, 'D');
    EXPECT_FALSE(s->nav_status);
}

TEST(NmeaSentence, RmcSouthWestEmptyAndNavStatus)
{
    const auto text = std::string("GNRMC,000000,V,3352.1234,S,15112.5000,W,,,010120,,,N,V");
    const auto r = parse(text);
    const auto s = decoded<rmc>(r, text);
    ASSERT_TRUE(s);
    EXPECT_EQ(s->status, 'V');
    EXPECT_DOUBLE_EQ(*s->lat_deg, -(33.0 + 52.1234 / 60.0));
    EXPECT_DOUBLE_EQ(*s->lon_deg, -(151.0 + 12.5 / 60.0));
    EXPECT_FALSE(s->sog_kn);
    EXPECT_FALSE(s->cog_true_deg);
    EXPECT_FALSE(s->magnetic_variation_deg);
    EXPECT_EQ(s->date->year, 2020);
    EXPECT_EQ(s->mode, 'N');
    EXPECT_EQ(s->nav_status, 'V');
}

TEST(NmeaSentence, RmcWithoutTheVariationLetterTakesTheModeOneFieldEarly)
{
    // A Saab R4 sends no E/W after an empty variation.
    const auto text
        = std::string("GPRMC,130711.00,A,5012.790800,N,00806.879600,W,0.5,3.0,010611,,A");
    const auto s = decoded<rmc>(parse(text), text);
    ASSERT_TRUE(s);
    EXPECT_EQ(s->mode, 'A');
    EXPECT_FALSE(s->magnetic_variation_deg);
}

TEST(NmeaSentence, Gga)
{
    const auto text = std::string(
        "GPGGA,204132.10,4205.733715,N,08802.040978,W,2,08,1.0,221.9,M,-33.8,M,3,0138");
    const auto s = decoded<gga>(parse(text), text);
    ASSERT_TRUE(s);
    EXPECT_DOUBLE_EQ(s->time->second, 32.1);
    EXPECT_DOUBLE_EQ(*s->lat_deg, 42.0 + 5.733715 / 60.0);
    EXPECT_DOUBLE_EQ(*s->lon_deg, -(88.0 + 2.040978 / 60.0));
    EXPECT_EQ(s->quality, 2);
    EXPECT_EQ(s->satellites, 8);
    EXPECT_DOUBLE_EQ(*s->hdop, 1.0);
    EXPECT_DOUBLE_EQ(*s->altitude_m, 221.9);
    EXPECT_DOUBLE_EQ(*s->geoid_separation_m, -33.8);
    EXPECT_DOUBLE_EQ(*s->dgps_age_s, 3.0);
    EXPECT_EQ(s->dgps_station, "0138");
}

TEST(NmeaSentence, GgaWithoutTheDgpsFieldsAndEmptyFix)
{
    const auto text = std::string("GPGGA,130711,5012.790800,N,00806.879600,W,2,,,,,,");
    const auto s = decoded<gga>(parse(text), text);
    ASSERT_TRUE(s);
    EXPECT_EQ(s->quality, 2);
    EXPECT_FALSE(s->satellites);
    EXPECT_FALSE(s->hdop);
    EXPECT_FALSE(s->altitude_m);
    EXPECT_FALSE(s->dgps_station);
    EXPECT_EQ(reason("GPGGA,130711,5012.790800,N,00806.879600,W,2,,,,"), "truncated");
}

TEST(NmeaSentence, Gns)
{
    const auto text
        = std::string("GNGNS,014035.00,4332.69262,S,17235.48549,E,RR,13,0.9,25.63,11.24,,,S");
    const auto s = decoded<gns>(parse(text), text);
    ASSERT_TRUE(s);
    EXPECT_DOUBLE_EQ(*s->lat_deg, -(43.0 + 32.69262 / 60.0));
    EXPECT_DOUBLE_EQ(*s->lon_deg, 172.0 + 35.48549 / 60.0);
    EXPECT_EQ(s->mode, "RR");
    EXPECT_EQ(s->satellites, 13);
    EXPECT_DOUBLE_EQ(*s->altitude_m, 25.63);
    EXPECT_DOUBLE_EQ(*s->geoid_separation_m, 11.24);
    EXPECT_EQ(s->nav_status, 'S');
    EXPECT_EQ(
        reason("GNGNS,014035.00,4332.69262,S,17235.48549,E,RX,13,0.9,25.63,11.24,,"), "bad_field");
}

TEST(NmeaSentence, GllWithAndWithoutStatus)
{
    auto text = std::string("GPGLL,6005.071,N,02332.346,E,095559,A,D");
    const auto s = decoded<gll>(parse(text), text);
    ASSERT_TRUE(s);
    EXPECT_DOUBLE_EQ(*s->lat_deg, 60.0 + 5.071 / 60.0);
    EXPECT_DOUBLE_EQ(*s->lon_deg, 23.0 + 32.346 / 60.0);
    EXPECT_EQ(s->time->hour, 9);
    EXPECT_EQ(s->status, 'A');
    EXPECT_EQ(s->mode, 'D');
    text = "GPGLL,4916.45,N,12311.12,W";
    const auto old = decoded<gll>(parse(text), text);
    ASSERT_TRUE(old);
    EXPECT_FALSE(old->status);
    EXPECT_FALSE(old->time);
    EXPECT_DOUBLE_EQ(*old->lon_deg, -(123.0 + 11.12 / 60.0));
}

TEST(NmeaSentence, Vtg)
{
    const auto text = std::string("INVTG,77.5,T,93.3,M,5.2,N,9.7,K,A");
    const auto r = parse(text);
    const auto s = decoded<vtg>(r, text);
    ASSERT_TRUE(s);
    EXPECT_EQ(std::get<sentence>(r).talker, "IN");
    EXPECT_DOUBLE_EQ(*s->cog_true_deg, 77.5);
    EXPECT_DOUBLE_EQ(*s->cog_magnetic_deg, 93.3);
    EXPECT_DOUBLE_EQ(*s->sog_kn, 5.2);
    EXPECT_DOUBLE_EQ(*s->sog_kmh, 9.7);
    EXPECT_EQ(s->mode, 'A');
    EXPECT_EQ(reason("GPVTG,77.5,M,93.3,M,5.2,N,9.7,K,A"), "bad_field");
}

TEST(NmeaSentence, ZdaWithAndWithoutDate)
{
    auto text = std::string("INZDA,194104,16,09,2006,-05,00");
    const auto r = parse(text);
    const auto s = decoded<zda>(r, text);
    ASSERT_TRUE(s);
    ASSERT_TRUE(s->date);
    EXPECT_EQ(s->date->year, 2006);
    EXPECT_EQ(s->date->month, 9);
    EXPECT_EQ(s->date->day, 16);
    EXPECT_EQ(s->zone_hours, -5);
    EXPECT_EQ(s->zone_minutes, 0);
    EXPECT_EQ(date_of(std::get<sentence>(r))->day, 16);
    text = "GPZDA,095559,,,,00,";
    const auto no_date = decoded<zda>(parse(text), text);
    ASSERT_TRUE(no_date);
    EXPECT_FALSE(no_date->date);
    EXPECT_EQ(no_date->time->minute, 55);
    EXPECT_EQ(no_date->zone_hours, 0);
    EXPECT_FALSE(no_date->zone_minutes);
    EXPECT_EQ(reason("GPZDA,095559,16,,2006,00,"), "bad_field"); // part of a date
    EXPECT_EQ(reason("GPZDA,095559,31,04,2006,00,"), "bad_field"); // 31 April
    EXPECT_EQ(reason("GPZDA,095559,29,02,2023,00,"), "bad_field");
    EXPECT_EQ(reason("GPZDA,095559,29,02,2024,00,"), "accepted");
    EXPECT_EQ(reason("GPZDA,095559,01,01,2024,14,"), "bad_field");
}

TEST(NmeaSentence, HeadingsAndTheEmptyHeading)
{
    auto text = std::string("HEHDT,4.0,T");
    const auto r = parse(text);
    EXPECT_EQ(std::get<sentence>(r).talker, "HE");
    EXPECT_DOUBLE_EQ(*decoded<hdt>(r, text)->heading_true_deg, 4.0);
    // An empty heading is accepted, with no value (docs/navigation.md).
    const auto empty = parse_sentence("$IIHDT,,T*0C");
    ASSERT_EQ(reason_of(empty), "accepted");
    EXPECT_FALSE(std::get<hdt>(std::get<sentence>(empty).data).heading_true_deg);
    const auto empty_m = parse_sentence("$IIHDM,,M*0C");
    ASSERT_EQ(reason_of(empty_m), "accepted");
    EXPECT_FALSE(std::get<hdm>(std::get<sentence>(empty_m).data).heading_magnetic_deg);

    text = "HCHDM,238.5,M";
    EXPECT_DOUBLE_EQ(*decoded<hdm>(parse(text), text)->heading_magnetic_deg, 238.5);
    EXPECT_EQ(reason("HCHDM,238.5,T"), "bad_field");

    text = "SDHDG,229.8,0.5,W,1.3,E";
    const auto g = decoded<hdg>(parse(text), text);
    ASSERT_TRUE(g);
    EXPECT_DOUBLE_EQ(*g->heading_sensor_deg, 229.8);
    EXPECT_DOUBLE_EQ(*g->deviation_deg, -0.5);
    EXPECT_DOUBLE_EQ(*g->variation_deg, 1.3);
    text = "SDHDG,229.8,,,1.3,E";
    EXPECT_FALSE(decoded<hdg>(parse(text), text)->deviation_deg);
    EXPECT_EQ(reason("SDHDG,229.8,,,1.3,"), "bad_field"); // a variation without E/W
    EXPECT_EQ(reason("SDHDG,229.8,,,1.3,X"), "bad_field");

    text = "GPTHS,77.52,E";
    const auto t = decoded<ths>(parse(text), text);
    ASSERT_TRUE(t);
    EXPECT_DOUBLE_EQ(*t->heading_true_deg, 77.52);
    EXPECT_EQ(t->mode, 'E');
    EXPECT_EQ(reason("GPTHS,77.52,X"), "bad_field");
}

TEST(NmeaSentence, RateOfTurn)
{
    auto text = std::string("HEROT,-12.5,A");
    const auto s = decoded<rot>(parse(text), text);
    ASSERT_TRUE(s);
    EXPECT_DOUBLE_EQ(*s->rate_deg_min, -12.5);
    EXPECT_EQ(s->status, 'A');
    EXPECT_EQ(reason("HEROT,12.5,B"), "bad_field");
    EXPECT_EQ(reason("HEROT,1e3,A"), "bad_field");
    EXPECT_EQ(reason("HEROT,"), "truncated");
}

TEST(NmeaSentence, Pashr)
{
    const auto text
        = std::string("PASHR,204132.000,010.51,T,+00.39,-00.79,-00.84,0.151,0.075,0.555,1,0");
    const auto r = parse(text);
    const auto s = decoded<pashr>(r, text);
    ASSERT_TRUE(s);
    EXPECT_EQ(std::get<sentence>(r).talker, "");
    EXPECT_EQ(std::get<sentence>(r).type, "PASHR");
    EXPECT_EQ(std::get<sentence>(r).address(), "PASHR");
    EXPECT_DOUBLE_EQ(s->time->second, 32.0);
    EXPECT_DOUBLE_EQ(*s->heading_deg, 10.51);
    EXPECT_TRUE(s->heading_true);
    EXPECT_DOUBLE_EQ(*s->roll_deg, 0.39);
    EXPECT_DOUBLE_EQ(*s->pitch_deg, -0.79);
    EXPECT_DOUBLE_EQ(*s->heave_m, -0.84);
    EXPECT_DOUBLE_EQ(*s->roll_accuracy_deg, 0.151);
    EXPECT_DOUBLE_EQ(*s->pitch_accuracy_deg, 0.075);
    EXPECT_DOUBLE_EQ(*s->heading_accuracy_deg, 0.555);
    EXPECT_EQ(s->gps_quality, 1);
    EXPECT_EQ(s->ins_status, 0);
    const auto no_t = parse("PASHR,204132.000,010.51,,+00.39,-00.79,-00.84");
    ASSERT_EQ(reason_of(no_t), "accepted");
    EXPECT_FALSE(std::get<pashr>(std::get<sentence>(no_t).data).heading_true);
    EXPECT_EQ(reason("PASHR,204132.000,010.51,M,+00.39,-00.79,-00.84"), "bad_field");
    EXPECT_EQ(reason("PASHR,204132.000,010.51,T,+00.39,-91.0,-00.84"), "bad_field");
    EXPECT_EQ(reason("PASHR,POS,0,10,204132.00"), "unsupported"); // Ashtech's other PASHR
    EXPECT_EQ(reason("PASHR,204132.000,010.51,T"), "truncated");
    EXPECT_EQ(reason("PGRME,15.0,M,45.0,M,25.0,M"), "unsupported");
}

TEST(NmeaSentence, AnyTalker)
{
    for (const std::string talker : {"GP", "GN", "GL", "GA", "GB", "IN", "II", "HE", "HC", "SD"}) {
        const auto r = parse(talker + "HDT,123.4,T");
        ASSERT_EQ(reason_of(r), "accepted") << talker;
        EXPECT_EQ(std::get<sentence>(r).talker, talker);
    }
}

TEST(NmeaSentence, TimeOfDayHelper)
{
    const auto with_time = std::get<sentence>(parse("GPGLL,6005.071,N,02332.346,E,095559.5,A,D"));
    ASSERT_TRUE(time_of_day(with_time));
    EXPECT_DOUBLE_EQ(time_of_day(with_time)->seconds_of_day(), 9 * 3600 + 55 * 60 + 59.5);
    EXPECT_FALSE(time_of_day(std::get<sentence>(parse("HEHDT,4.0,T"))));
    EXPECT_FALSE(date_of(with_time));
}

TEST(NmeaSentence, FieldRanges)
{
    const std::string tail = ",A,4807.038,N,01131.000,E,022.4,084.4,230394,003.1,W";
    EXPECT_EQ(reason("GPRMC,123519" + tail), "accepted");
    EXPECT_EQ(reason("GPRMC,243519" + tail), "bad_field"); // hour 24
    EXPECT_EQ(reason("GPRMC,126019" + tail), "bad_field"); // minute 60
    EXPECT_EQ(reason("GPRMC,123560.5" + tail), "accepted"); // a leap second
    EXPECT_EQ(reason("GPRMC,123561" + tail), "bad_field");
    EXPECT_EQ(reason("GPRMC,12351" + tail), "bad_field");
    EXPECT_EQ(reason("GPRMC,123519." + tail), "bad_field");
    EXPECT_EQ(reason("GPRMC,12a519" + tail), "bad_field");

    const auto rmc_with = [](const std::string& lat, const std::string& lon, const std::string& sog,
                              const std::string& cog, const std::string& date,
                              const std::string& var) {
        return reason(
            "GPRMC,123519,A," + lat + "," + lon + "," + sog + "," + cog + "," + date + "," + var);
    };
    const std::string lat = "4807.038,N", lon = "01131.000,E", var = "003.1,W";
    EXPECT_EQ(rmc_with("9000.000,N", lon, "1", "1", "230394", var), "accepted");
    EXPECT_EQ(rmc_with("9000.001,N", lon, "1", "1", "230394", var), "bad_field");
    EXPECT_EQ(rmc_with("9100.000,N", lon, "1", "1", "230394", var), "bad_field");
    EXPECT_EQ(rmc_with("4860.000,N", lon, "1", "1", "230394", var), "bad_field"); // minutes 60
    EXPECT_EQ(rmc_with("4807.038,E", lon, "1", "1", "230394", var), "bad_field");
    EXPECT_EQ(rmc_with("4807.038,", lon, "1", "1", "230394", var), "bad_field");
    EXPECT_EQ(rmc_with(",N", lon, "1", "1", "230394", var), "bad_field");
    EXPECT_EQ(rmc_with("-4807.038,N", lon, "1", "1", "230394", var), "bad_field");
    EXPECT_EQ(rmc_with("48.07,N", lon, "1", "1", "230394", var), "bad_field");
    EXPECT_EQ(rmc_with(lat, "18000.000,W", "1", "1", "230394", var), "accepted");
    EXPECT_EQ(rmc_with(lat, "18000.100,W", "1", "1", "230394", var), "bad_field");
    EXPECT_EQ(rmc_with(lat, "01131.000,N", "1", "1", "230394", var), "bad_field");
    EXPECT_EQ(rmc_with(lat, lon, "-0.1", "1", "230394", var), "bad_field");
    EXPECT_EQ(rmc_with(lat, lon, "nan", "1", "230394", var), "bad_field");
    EXPECT_EQ(rmc_with(lat, lon, "inf", "1", "230394", var), "bad_field");
    EXPECT_EQ(rmc_with(lat, lon, "1e3", "1", "230394", var), "bad_field");
    EXPECT_EQ(rmc_with(lat, lon, " 1", "1", "230394", var), "bad_field");
    EXPECT_EQ(rmc_with(lat, lon, ".", "1", "230394", var), "bad_field");
    EXPECT_EQ(rmc_with(lat, lon, "1", "360.0", "230394", var), "accepted");
    EXPECT_EQ(rmc_with(lat, lon, "1", "360.1", "230394", var), "bad_field");
    EXPECT_EQ(rmc_with(lat, lon, "1", "-1", "230394", var), "bad_field");
    EXPECT_EQ(rmc_with(lat, lon, "1", "1", "290223", var), "bad_field");
    EXPECT_EQ(rmc_with(lat, lon, "1", "1", "290224", var), "accepted");
    EXPECT_EQ(rmc_with(lat, lon, "1", "1", "001224", var), "bad_field");
    EXPECT_EQ(rmc_with(lat, lon, "1", "1", "011324", var), "bad_field");
    EXPECT_EQ(rmc_with(lat, lon, "1", "1", "23039", var), "bad_field");
    EXPECT_EQ(rmc_with(lat, lon, "1", "1", "230394", "180.1,W"), "bad_field");
    EXPECT_EQ(rmc_with(lat, lon, "1", "1", "230394", "3.1,N"), "bad_field");
    EXPECT_EQ(reason("GPRMC,123519,X,4807.038,N,01131.000,E,1,1,230394,,"), "bad_field");
    EXPECT_EQ(reason("GPRMC,123519,A,4807.038,N,01131.000,E,1,1,230394,,,Q"), "bad_field");

    const std::string gga_head = "GPGGA,123519,4807.038,N,01131.000,E,";
    EXPECT_EQ(reason(gga_head + "8,08,0.9,545.4,M,46.9,M,,"), "accepted");
    EXPECT_EQ(reason(gga_head + "9,08,0.9,545.4,M,46.9,M,,"), "bad_field");
    EXPECT_EQ(reason(gga_head + "1,100,0.9,545.4,M,46.9,M,,"), "bad_field");
    EXPECT_EQ(reason(gga_head + "1,08,-0.9,545.4,M,46.9,M,,"), "bad_field");
    EXPECT_EQ(reason(gga_head + "1,08,0.9,545.4,F,46.9,M,,"), "bad_field");
    EXPECT_EQ(reason(gga_head + "1,08,0.9,545.4,M,46.9,M,-1,"), "bad_field");
    EXPECT_EQ(reason(gga_head + "1.5,08,0.9,545.4,M,46.9,M,,"), "bad_field");

    // The field a rejection names, 1-based after the address.
    const auto r = parse("GPGGA,123519,4807.038,N,01131.000,E,9,08,0.9,545.4,M,46.9,M,,");
    EXPECT_EQ(std::get<rejection>(r).field, 6u);
    EXPECT_EQ(std::get<rejection>(r).address, "GPGGA");
}

TEST(NmeaSentence, RejectReasons)
{
    EXPECT_EQ(reason_of(parse_sentence("")), "empty");
    EXPECT_EQ(reason_of(parse_sentence("GPHDT,4.0,T*2B")), "no_start");
    EXPECT_EQ(reason_of(parse_sentence("$HEHDT,4.0,T*2B")), "accepted");
    EXPECT_EQ(reason_of(parse_sentence("$HEHDT,4.0,T*2b")), "accepted");
    EXPECT_EQ(reason_of(parse_sentence("$HEHDT,4.0,T*2C")), "bad_checksum");
    EXPECT_EQ(reason_of(parse_sentence("$HEHDT,4.0,T*2")), "bad_checksum");
    EXPECT_EQ(reason_of(parse_sentence("$HEHDT,4.0,T*2B ")), "bad_checksum");
    EXPECT_EQ(reason_of(parse_sentence("$HEHDT,4.0,T*G1")), "bad_checksum");
    EXPECT_EQ(reason_of(parse_sentence("$HEHDT,4.0,T")), "no_checksum");
    EXPECT_EQ(
        reason_of(parse_sentence("$HEHDT,4.0,T", {.allow_missing_checksum = true})), "accepted");
    EXPECT_EQ(reason_of(parse_sentence(with_checksum("HEHDT,4.0,T") + "\x01")), "bad_character");
    EXPECT_EQ(reason_of(parse_sentence(std::string("$HEHDT,4.0\0,T*2B", 16))), "bad_character");
    EXPECT_EQ(reason_of(parse_sentence(with_checksum("HEHDT,4.0,T\xb0"))), "bad_character");
    EXPECT_EQ(reason_of(parse_sentence(with_checksum("GPGGA,1234" + std::string("$GPHDT,1,T")))),
        "spliced");
    EXPECT_EQ(
        reason_of(parse_sentence(with_checksum("GPVTG," + std::string(80, '1')))), "too_long");
    EXPECT_EQ(reason("HEHD,4.0,T"), "bad_address");
    EXPECT_EQ(reason("HEHDTX,4.0,T"), "bad_address");
    EXPECT_EQ(reason("hehdt,4.0,T"), "bad_address");
    EXPECT_EQ(reason(",4.0,T"), "bad_address");
    EXPECT_EQ(reason("HEHDT"), "truncated");
    EXPECT_EQ(reason("HEHDT,4.0"), "truncated");
    EXPECT_EQ(reason("HEHDT,400.0,T"), "bad_field");
    EXPECT_EQ(reason("GPGSV,3,1,12,13,73,068,33"), "unsupported");
    EXPECT_EQ(reason_of(parse_sentence(
                  with_checksum("AIVDO,1,1,,B,13`kvwO005wJnb0Lfo:@7P8F05`L,0", '!'))),
        "unsupported");
    // 80 characters is the longest a sentence may be (82 with CR LF).
    const auto body79 = [](std::size_t n) { return "GPVTG," + std::string(n - 6, ','); };
    EXPECT_EQ(with_checksum(body79(76)).size(), 80u);
    EXPECT_EQ(reason_of(parse_sentence(with_checksum(body79(76)))), "accepted");
    EXPECT_EQ(reason_of(parse_sentence(with_checksum(body79(77)))), "too_long");
}

TEST(NmeaSentence, ReasonNamesAreStableAndDistinct)
{
    const char* names[] = {"empty", "no_start", "too_long", "spliced", "bad_character",
        "no_checksum", "bad_checksum", "bad_address", "truncated", "bad_field", "unsupported"};
    static_assert(std::size(names) == reject_reason_count);
    for (std::size_t i = 0; i < reject_reason_count; ++i) {
        EXPECT_EQ(to_string(static_cast<reject_reason>(i)), names[i]);
        EXPECT_EQ(is_error(static_cast<reject_reason>(i)), std::string(names[i]) != "unsupported");
    }
}

} // namespace
