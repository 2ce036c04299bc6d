// The credential check against files the openssl command line makes
// (tests/security/make_test_credentials.sh): one good set, then one bad variant per rule,
// each refused with a message naming the file and the reason.
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cstdlib>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <string>

#include "security/credentials.hpp"

namespace {

namespace fs = std::filesystem;
using ddmr::security::check_credentials;
using ddmr::security::CredentialError;
using ddmr::security::CredentialFiles;

std::chrono::system_clock::time_point utc(int year, int month, int day) {
  std::tm tm{};
  tm.tm_year = year - 1900;
  tm.tm_mon = month - 1;
  tm.tm_mday = day;
  tm.tm_hour = 12;
  return std::chrono::system_clock::from_time_t(timegm(&tm));
}

// Inside every validity period of the good set (see the script's dates).
const auto good_time = utc(2026, 6, 1);

class Credentials : public ::testing::Test {
 protected:
  void SetUp() override {
    std::string pattern = (fs::temp_directory_path() / "ddmr-credentials-XXXXXX").string();
    ASSERT_NE(mkdtemp(pattern.data()), nullptr);
    dir = pattern;
    const std::string command = "bash " DDMR_SOURCE_DIR "/tests/security/make_test_credentials.sh " + dir.string();
    ASSERT_EQ(std::system(command.c_str()), 0) << command;
    files = {path("identity_ca/cert.pem"),    path("cert.pem"),       path("key.pem"),
             path("permissions_ca/cert.pem"), path("governance.p7s"), path("permissions.p7s")};
  }
  void TearDown() override { fs::remove_all(dir); }

  std::string path(const std::string& name) const { return (dir / name).string(); }
  std::string write(const std::string& name, const std::string& content) const {
    std::ofstream(path(name)) << content;
    return path(name);
  }

  // The message check_credentials refuses `bad` with at `now` ("" if it accepts them).
  static std::string refusal(const CredentialFiles& bad, std::chrono::system_clock::time_point now = good_time) {
    try {
      check_credentials(bad, now);
    } catch (const CredentialError& error) {
      return error.what();
    }
    return "";
  }

  fs::path dir;
  CredentialFiles files;
};

TEST_F(Credentials, a_good_set_passes) { EXPECT_EQ(refusal(files), ""); }

TEST_F(Credentials, a_missing_file_is_refused) {
  files.private_key = path("no-such-key.pem");
  EXPECT_EQ(refusal(files), files.private_key + ": no such file");
}

TEST_F(Credentials, a_directory_in_place_of_a_file_is_refused) {
  files.identity_ca = path("identity_ca");
  EXPECT_EQ(refusal(files), files.identity_ca + ": is a directory, not a file");
}

TEST_F(Credentials, a_fifo_in_place_of_a_file_is_refused_without_blocking) {
  files.governance = path("governance.fifo");
  ASSERT_EQ(mkfifo(files.governance.c_str(), 0600), 0);
  EXPECT_EQ(refusal(files), files.governance + ": is not a regular file");
}

TEST_F(Credentials, a_file_without_read_permission_is_refused) {
  if (geteuid() == 0) GTEST_SKIP() << "root reads any file: no permission can be denied to this test";
  fs::permissions(files.identity_cert, fs::perms::none);
  EXPECT_EQ(refusal(files), files.identity_cert + ": cannot be read (Permission denied)");
}

TEST_F(Credentials, a_file_that_is_not_pem_is_refused) {
  files.identity_cert = write("cert.der", "certainly not a certificate\n");
  EXPECT_EQ(refusal(files), files.identity_cert + ": not PEM (no -----BEGIN line); expected a PEM certificate");
}

TEST_F(Credentials, a_key_in_place_of_a_certificate_is_refused) {
  files.identity_cert = files.private_key;
  EXPECT_EQ(refusal(files), files.identity_cert + ": holds no PEM certificate");
}

TEST_F(Credentials, a_certificate_in_place_of_the_key_is_refused) {
  files.private_key = files.identity_cert;
  EXPECT_EQ(refusal(files), files.private_key + ": holds no PEM private key");
}

TEST_F(Credentials, a_pem_file_in_place_of_smime_is_refused) {
  files.permissions = files.identity_cert;
  EXPECT_EQ(refusal(files).rfind(files.permissions + ": not S/MIME (", 0), 0u) << refusal(files);
}

TEST_F(Credentials, an_identity_cert_that_expired_is_refused) {
  EXPECT_EQ(refusal(files, utc(2036, 1, 1)), files.identity_cert + ": expired on 2035-01-01 00:00:00 UTC");
}

TEST_F(Credentials, an_identity_cert_not_yet_valid_is_refused) {
  EXPECT_EQ(refusal(files, utc(2020, 6, 1)), files.identity_cert + ": not valid before 2021-01-01 00:00:00 UTC");
}

TEST_F(Credentials, an_identity_ca_not_yet_valid_is_refused) {
  EXPECT_EQ(refusal(files, utc(2019, 6, 1)), files.identity_ca + ": not valid before 2020-01-01 00:00:00 UTC");
}

TEST_F(Credentials, an_expired_permissions_ca_is_refused) {
  files.permissions_ca = path("short_lived_ca/cert.pem");
  EXPECT_EQ(refusal(files, utc(2031, 1, 1)), files.permissions_ca + ": expired on 2030-01-01 00:00:00 UTC");
}

TEST_F(Credentials, a_cert_issued_by_another_ca_is_refused) {
  files.identity_cert = path("cert_from_other_ca.pem");
  EXPECT_EQ(refusal(files), files.identity_cert + ": not issued by the identity CA " + files.identity_ca +
                                " (unable to get local issuer certificate)");
}

TEST_F(Credentials, a_cert_signed_with_sha384_is_refused_as_fast_dds_refuses_it) {
  files.identity_cert = path("cert_sha384.pem");
  EXPECT_EQ(refusal(files), files.identity_cert +
                                ": signed with ecdsa-with-SHA384; Fast DDS 2.9.1 accepts only ecdsa-with-SHA256, "
                                "sha256WithRSAEncryption or sha1WithRSAEncryption");
}

TEST_F(Credentials, the_key_of_another_cert_is_refused) {
  files.private_key = path("key_of_another_cert.pem");
  EXPECT_EQ(refusal(files), files.private_key + ": is not the key of the certificate " + files.identity_cert);
}

TEST_F(Credentials, governance_signed_by_another_ca_is_refused) {
  files.governance = path("governance_from_other_ca.p7s");
  EXPECT_EQ(refusal(files), files.governance + ": not signed by the permissions CA " + files.permissions_ca +
                                " (self-signed certificate)");
}

TEST_F(Credentials, governance_signed_as_binary_is_refused_as_fast_dds_refuses_it) {
  files.governance = path("governance_not_text.p7s");
  EXPECT_EQ(refusal(files), files.governance + ": not signed as text/plain (sign with openssl smime -sign -text)");
}

TEST_F(Credentials, governance_without_domain_access_rules_is_refused) {
  files.governance = path("governance_without_rules.p7s");
  EXPECT_EQ(refusal(files), files.governance + ": the first element in <dds> is not <domain_access_rules>");
}

TEST_F(Credentials, permissions_tampered_after_signing_are_refused) {
  files.permissions = path("permissions_tampered.p7s");
  EXPECT_EQ(refusal(files), files.permissions + ": changed after signing (the content does not match its signature)");
}

TEST_F(Credentials, permissions_for_another_subject_are_refused) {
  files.permissions = path("permissions_for_robot_2.p7s");
  EXPECT_EQ(refusal(files), files.permissions +
                                ": no grant has the <subject_name> \"CN=robot-1,O=ddmr test,C=ES\" of " +
                                files.identity_cert + " (compared as written, part by part, in this order)");
}

TEST_F(Credentials, a_subject_name_in_openssl_print_order_is_refused_as_fast_dds_refuses_it) {
  files.permissions = path("permissions_reversed_subject.p7s");
  EXPECT_NE(refusal(files).find("no grant has the <subject_name>"), std::string::npos) << refusal(files);
}

TEST_F(Credentials, permissions_whose_validity_is_over_are_refused) {
  const std::string message = refusal(files, utc(2031, 1, 1));
  const std::string reason =
      ": grant \"robot-1\" is valid from 2021-01-01T00:00:00 to 2030-01-01T00:00:00, not at 2031-01-0";
  EXPECT_EQ(message.rfind(files.permissions + reason, 0), 0u) << message;  // the day depends on the time zone
}

}  // namespace
