// harbour::security without DDS: the role table's rights, the documents' form, and a directory
// made by `init` with the openssl tool (the signatures verified by openssl against the CA), the
// fragment per role, and the refusals: unknown role, missing files, expired permissions.

#include "harbour/common/error.hpp"
#include "harbour/security/security.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <unistd.h>

namespace {

namespace fs = std::filesystem;
namespace hs = harbour::security;
using ::testing::HasSubstr;

bool has(const std::vector<std::string>& v, const std::string& x)
{
    return std::find(v.begin(), v.end(), x) != v.end();
}

std::string slurp(const fs::path& p)
{
    std::ifstream in(p);
    std::ostringstream s;
    s << in.rdbuf();
    return s.str();
}

TEST(security_roles, only_commanders_write_commands_and_only_the_trainer_writes_models)
{
    for (const auto& r : hs::roles()) {
        const bool commander = r.role == "controller" || r.role == "pilot" || r.role == "dashboard";
        EXPECT_EQ(has(r.publish, "harbour_ShipCommand"), commander) << r.role;
        EXPECT_EQ(has(r.publish, "harbour_ModelUpdate"), r.role == "trainer") << r.role;
        EXPECT_EQ(has(r.publish, "harbour_ShipState"), r.role == "plant" || r.role == "nav")
            << r.role;
        // Everyone takes part in the readiness handshake.
        EXPECT_TRUE(has(r.publish, "harbour_Presence") && has(r.subscribe, "harbour_Presence"))
            << r.role;
    }
    EXPECT_TRUE(has(hs::rights_of("plant").subscribe, "harbour_ShipCommand"));
    EXPECT_TRUE(has(hs::rights_of("controller").subscribe, "harbour_ModelUpdate"));
    EXPECT_FALSE(has(hs::rights_of("logger").publish, "harbour_RunControl"));
    EXPECT_THROW(hs::rights_of("rogue"), harbour::common::input_error);
}

TEST(security_documents, times_round_trip_and_bad_ones_are_refused)
{
    const auto t = hs::parse_dds_time("2027-12-16T03:52:50", "t");
    EXPECT_EQ(hs::to_dds_time(t), "2027-12-16T03:52:50");
    EXPECT_THROW(hs::parse_dds_time("2027-12-16", "t"), harbour::common::input_error);
    EXPECT_THROW(hs::parse_dds_time("tomorrow", "t"), harbour::common::input_error);
}

TEST(security_documents, permissions_name_the_subject_validity_and_topics)
{
    const auto from = hs::parse_dds_time("2026-01-01T00:00:00", "t");
    const auto until = hs::parse_dds_time("2027-01-01T00:00:00", "t");
    const auto x = hs::permissions_xml(
        hs::rights_of("plant"), "CN=harbour-plant,O=harbour", from, until, 5, 9);
    EXPECT_THAT(x, HasSubstr("<subject_name>CN=harbour-plant,O=harbour</subject_name>"));
    EXPECT_THAT(x, HasSubstr("<not_before>2026-01-01T00:00:00</not_before>"));
    EXPECT_THAT(x, HasSubstr("<not_after>2027-01-01T00:00:00</not_after>"));
    EXPECT_THAT(x, HasSubstr("<min>5</min><max>9</max>"));
    EXPECT_THAT(x, HasSubstr("<default>DENY</default>"));
    const auto pub = x.substr(x.find("<publish>"), x.find("</publish>") - x.find("<publish>"));
    EXPECT_THAT(pub, HasSubstr("harbour_ShipState"));
    EXPECT_EQ(pub.find("harbour_ShipCommand<"), std::string::npos) << pub;
    const auto g = hs::governance_xml(0, 230);
    EXPECT_THAT(g, HasSubstr("<allow_unauthenticated_participants>false<"));
    EXPECT_THAT(g, HasSubstr("<enable_join_access_control>true<"));
    EXPECT_THAT(g, HasSubstr("<data_protection_kind>ENCRYPT<"));
    EXPECT_THAT(g, HasSubstr("<enable_write_access_control>true<"));
}

class security_dir : public ::testing::Test {
protected:
    static inline fs::path dir;
    static void SetUpTestSuite()
    {
        dir = fs::temp_directory_path() / ("harbour-security-" + std::to_string(::getpid()));
        fs::remove_all(dir);
        hs::init_options o;
        o.days = 30;
        o.vessels = {"boat1"};
        hs::init(dir.string(), o);
    }
    static void TearDownTestSuite() { fs::remove_all(dir); }
};

TEST_F(security_dir, every_role_has_an_identity_and_signed_permissions_the_ca_verifies)
{
    for (const auto& r : hs::roles()) {
        const auto rd = dir / r.role;
        ASSERT_TRUE(fs::exists(rd / "cert.pem")) << r.role;
        EXPECT_EQ(
            fs::status(rd / "key.pem").permissions() & fs::perms::others_read, fs::perms::none);
        EXPECT_THAT(slurp(rd / "permissions.xml"),
            HasSubstr("<subject_name>CN=harbour-" + r.role + ",O=harbour</subject_name>"));
        // The signature holds (openssl checks it against the CA, as Cyclone does).
        const std::string cmd = "openssl smime -verify -in " + (rd / "permissions.p7s").string()
            + " -CAfile " + (dir / "ca.pem").string() + " -out /dev/null 2>/dev/null";
        EXPECT_EQ(std::system(cmd.c_str()), 0) << r.role;
        const std::string vc = "openssl verify -CAfile " + (dir / "ca.pem").string() + " "
            + (rd / "cert.pem").string() + " >/dev/null 2>&1";
        EXPECT_EQ(std::system(vc.c_str()), 0) << r.role;
    }
    const std::string g = "openssl smime -verify -in " + (dir / "governance.p7s").string()
        + " -CAfile " + (dir / "ca.pem").string() + " -out /dev/null 2>/dev/null";
    EXPECT_EQ(std::system(g.c_str()), 0);
    EXPECT_THROW(hs::init(dir.string(), {}), harbour::common::input_error); // not twice
}

TEST_F(security_dir, the_fragment_names_the_role_files_by_absolute_uri)
{
    const auto f = hs::cyclone_fragment(dir.string(), "plant");
    EXPECT_THAT(f, HasSubstr("<IdentityCertificate>file:" + (dir / "plant/cert.pem").string()));
    EXPECT_THAT(f, HasSubstr("<Permissions>file:" + (dir / "plant/permissions.p7s").string()));
    EXPECT_THAT(f, HasSubstr("<Governance>file:" + (dir / "governance.p7s").string()));
    EXPECT_EQ(hs::participant_config("file:///x.xml", dir.string(), "plant"), "file:///x.xml," + f);
    const auto doc = hs::cyclone_config(dir.string(), "dashboard");
    EXPECT_THAT(doc, HasSubstr("<CycloneDDS"));
    EXPECT_THAT(doc, HasSubstr("dashboard/permissions.p7s"));
    EXPECT_THROW(hs::cyclone_fragment(dir.string(), "rogue"), harbour::common::input_error);
    EXPECT_THROW(
        hs::cyclone_fragment((dir / "nothing").string(), "plant"), harbour::common::input_error);
    EXPECT_THROW(hs::cyclone_fragment("a,b", "plant"), harbour::common::input_error);
}

TEST_F(security_dir, expired_permissions_are_refused_naming_the_renewal_and_renew_fixes_them)
{
    const auto past = std::chrono::system_clock::now() - std::chrono::hours(1);
    hs::renew(dir.string(), past);
    try {
        hs::cyclone_fragment(dir.string(), "pilot");
        FAIL() << "expired permissions were taken";
    } catch (const harbour::common::input_error& e) {
        EXPECT_THAT(e.what(), HasSubstr("expired at"));
        EXPECT_THAT(e.what(), HasSubstr("harbour security renew"));
    }
    hs::renew(dir.string(), std::chrono::system_clock::now() + std::chrono::hours(48));
    EXPECT_NO_THROW(hs::cyclone_fragment(dir.string(), "pilot"));
}

} // namespace
